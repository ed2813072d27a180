# The PX4 offboard bridge behind `supertwist fly`: the state machine that brings a PX4 vehicle into
# OFFBOARD and flies a scenario with its failsafes (offboard_bridge.hpp), and the real-time loop, the
# flight recorder and the summary (offboard_runtime.hpp, loop_timing.hpp). It flies scenarios, so it
# sits on top of the experiment layer.
find_package(nlohmann_json 3.10 REQUIRED)
supertwist_add_library(supertwist_bridge bridge
  offboard_bridge.cpp
  offboard_runtime.cpp
  loop_timing.cpp
  PUBLIC_DEPS supertwist::mavlink supertwist::experiment
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
supertwist_install(supertwist_bridge bridge)

# The rig (test/bridge_rig.hpp) flies the bridge against the simulated vehicle of sitl/, in lock-step
# on in-memory datagram queues; it flies the shipped short scenario (examples/fly_short.yaml), like
# the loopback tests.
supertwist_add_test(bridge_test test/offboard_bridge_test.cpp LIBS supertwist::bridge supertwist::sitl)
if(TARGET bridge_test)
  target_compile_definitions(bridge_test PRIVATE SUPERTWIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
