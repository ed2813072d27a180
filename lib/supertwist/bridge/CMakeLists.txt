# The PX4 offboard bridge behind `supertwist fly`: the state machine that brings a PX4 vehicle into
# OFFBOARD and flies a mission with its failsafes (offboard_bridge.hpp, mission.hpp), the real-time
# loop and the flight recorder (offboard_runtime.hpp, loop_timing.hpp). It flies a real vehicle, so
# it knows nothing of the simulator or of the experiment layer: `supertwist fly` turns a scenario
# into a Mission and composes the summary.
supertwist_add_library(supertwist_bridge bridge
  offboard_bridge.cpp
  offboard_runtime.cpp
  loop_timing.cpp
  PUBLIC_DEPS supertwist::mavlink supertwist::control supertwist::reference supertwist::baselines
              supertwist::fault supertwist::record supertwist::math)
supertwist_install(supertwist_bridge bridge)

# The rig (test/bridge_rig.hpp) flies the bridge against the simulated vehicle of sitl/, in lock-step
# on in-memory datagram queues; it flies the shipped short scenario (examples/fly_short.yaml), like
# the loopback tests, and compares the flight with the same scenario run in-process (experiment).
supertwist_add_test(bridge_test test/offboard_bridge_test.cpp
  LIBS supertwist::bridge supertwist::sitl supertwist::experiment)
if(TARGET bridge_test)
  target_compile_definitions(bridge_test PRIVATE SUPERTWIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
