# MAVLink v2: codec, frame conversion NED/FRD <-> ENU/FLU, offboard-message state helpers, the UDP
# transport and the PacketIo/Clock interfaces of a real-time endpoint (link_io.hpp). No PX4 policy:
# the bridge (`fly`, bridge/) and the simulated MAVLink vehicle (`sitl`, sitl/) build on it.
# Message signing's SHA-256 comes from nettle (Debian's nettle-dev), found through pkg-config here
# and again by the installed package (cmake/supertwistConfig.cmake.in).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SUPERTWIST_NETTLE REQUIRED IMPORTED_TARGET GLOBAL nettle)
supertwist_add_library(supertwist_mavlink mavlink
  codec.cpp
  frame_conversion.cpp
  vehicle_state.cpp
  udp_link.cpp
  link_io.cpp
  signing.cpp
  time_sync.cpp
  PUBLIC_DEPS supertwist::math
  PRIVATE_DEPS PkgConfig::SUPERTWIST_NETTLE)
supertwist_install(supertwist_mavlink mavlink)

supertwist_add_test(mavlink_test
  test/crc_test.cpp
  test/messages_test.cpp
  test/codec_test.cpp
  test/signing_test.cpp
  test/frame_conversion_test.cpp
  test/vehicle_state_test.cpp
  test/udp_link_test.cpp
  test/time_sync_test.cpp
  LIBS supertwist::mavlink)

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
