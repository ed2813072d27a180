# MAVLink v2: codec, frame conversion NED/FRD <-> ENU/FLU, offboard-message state
# helpers and the UDP transport. The bridge (`fly`) and the MAVLink vehicle (`sitl`) build on it.
supertwist_add_library(supertwist_mavlink mavlink
  codec.cpp
  frame_conversion.cpp
  vehicle_state.cpp
  udp_link.cpp
  PUBLIC_DEPS supertwist::math)
install(TARGETS supertwist_mavlink EXPORT supertwistTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The offboard bridge (`fly`) and the simulated MAVLink vehicle (`sitl`): they fly scenarios, so
# they sit on top of the experiment layer; the codec above stays free of it.
find_package(nlohmann_json 3.10 REQUIRED)
supertwist_add_library(supertwist_bridge bridge
  link_io.cpp
  link_impairment.cpp
  loop_timing.cpp
  offboard_bridge.cpp
  offboard_runtime.cpp
  sitl_vehicle.cpp
  sitl_runtime.cpp
  PUBLIC_DEPS supertwist::mavlink supertwist::experiment
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
install(TARGETS supertwist_bridge EXPORT supertwistTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

supertwist_add_test(mavlink_test
  test/crc_test.cpp
  test/messages_test.cpp
  test/codec_test.cpp
  test/frame_conversion_test.cpp
  test/vehicle_state_test.cpp
  test/udp_link_test.cpp
  LIBS supertwist::mavlink)

supertwist_add_test(bridge_test
  test/offboard_bridge_test.cpp
  test/sitl_vehicle_test.cpp
  test/link_impairment_test.cpp
  LIBS supertwist::bridge)
if(TARGET bridge_test)
  # The rig flies the shipped short scenario (examples/fly_short.yaml), like the loopback tests.
  target_compile_definitions(bridge_test PRIVATE SUPERTWIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Interoperability with an independent implementation (npm node-mavlink), see
# tests/mavlink_interop/README.md. The set-up installs the package into the build tree.
if(SUPERTWIST_BUILD_TESTS)
  set(_interop_src ${PROJECT_SOURCE_DIR}/tests/mavlink_interop)
  set(_interop_dir ${PROJECT_BINARY_DIR}/mavlink_interop)
  add_executable(mavlink_interop_tool ${_interop_src}/interop_tool.cpp)
  target_link_libraries(mavlink_interop_tool PRIVATE supertwist::mavlink)
  add_test(NAME mavlink.interop.setup
           COMMAND ${_interop_src}/setup.sh ${_interop_dir})
  set_tests_properties(mavlink.interop.setup PROPERTIES
    FIXTURES_SETUP mavlink_node LABELS "integration;interop" TIMEOUT 600)
  add_test(NAME mavlink.interop.node_mavlink
           COMMAND node ${_interop_src}/interop.cjs
                   --tool $<TARGET_FILE:mavlink_interop_tool> --modules ${_interop_dir}/node_modules
                   --work ${_interop_dir}/work)
  set_tests_properties(mavlink.interop.node_mavlink PROPERTIES
    FIXTURES_REQUIRED mavlink_node LABELS "integration;interop" TIMEOUT 120)
endif()
