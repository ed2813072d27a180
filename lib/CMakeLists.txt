# Library areas, one folder = one CMake target = one layer, in data-flow order: an area includes
# only areas above it in this list (tests/layering/check_layers.sh holds the table and checks it).
add_subdirectory(supertwist/math)        # supertwist::math     types, rotations, scalar helpers, drag, argument checks
add_subdirectory(supertwist/control)     # supertwist::control  vehicle model, observer, STC, normaliser, the paper's step
add_subdirectory(supertwist/control/reference)  # supertwist::reference  trajectories: hover, circle, lemniscate
add_subdirectory(supertwist/control/baselines)  # supertwist::baselines  OuterLoopController, its factory, the baseline controllers
add_subdirectory(supertwist)             # supertwist::core     the umbrella for library users (no sources)
add_subdirectory(supertwist/fault)       # supertwist::fault    fault schedules and their injection at the command
add_subdirectory(supertwist/sim)         # supertwist::sim      6-DOF plant, PX4-like inner loop, sensors, scheduler
add_subdirectory(supertwist/record)      # supertwist::record   the flight record: log rows, log.csv text, number format
add_subdirectory(supertwist/experiment)
add_subdirectory(supertwist/mavlink)     # supertwist::mavlink  MAVLink v2 codec, frame conversion, UDP, PacketIo/Clock
add_subdirectory(supertwist/ulog)        # supertwist::ulog     PX4 ULog flight-log reader (standard library only)
add_subdirectory(supertwist/learn)       # supertwist::learn    recorded flights: ULog / log.csv, observer replay, hover thrust
add_subdirectory(supertwist/bridge)      # supertwist::bridge   the PX4 offboard bridge (`fly`)
add_subdirectory(supertwist/sitl)        # supertwist::sitl     the simulator as a MAVLink vehicle (`sitl`)
