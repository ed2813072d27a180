# ULog: a streaming reader of PX4's flight log format (header, flag bits, formats with nested types
# and arrays, subscriptions, typed data, info, parameters, logged strings, dropouts, sync). Depends
# on nothing but the standard library.
supertwist_add_library(supertwist_ulog ulog
  ulog.cpp)
supertwist_install(supertwist_ulog ulog)

supertwist_add_test(ulog_test
  test/ulog_test.cpp
  test/ulog_samples_test.cpp
  LIBS supertwist::ulog)
# The PX4 sample logs the sample tests read (skipped when the folder is absent).
set(SUPERTWIST_ULOG_DATA "${PROJECT_SOURCE_DIR}/../shared/data/ulog" CACHE PATH
    "Folder of the PX4 sample logs the ULog tests read (tests skip when it is absent)")
if(TARGET ulog_test)
  target_compile_definitions(ulog_test PRIVATE SUPERTWIST_ULOG_DATA="${SUPERTWIST_ULOG_DATA}")
endif()

# Interoperability with an independent reader (npm @foxglove/ulog) on the sample logs, see
# tests/ulog_interop/README.md. The set-up installs the package into the build tree.
if(SUPERTWIST_BUILD_TESTS)
  set(_ulog_interop_src ${PROJECT_SOURCE_DIR}/tests/ulog_interop)
  set(_ulog_interop_dir ${PROJECT_BINARY_DIR}/ulog_interop)
  add_executable(ulog_interop_tool ${_ulog_interop_src}/interop_tool.cpp)
  target_link_libraries(ulog_interop_tool PRIVATE supertwist::ulog)
  add_test(NAME ulog.interop.setup
           COMMAND ${_ulog_interop_src}/setup.sh ${_ulog_interop_dir})
  set_tests_properties(ulog.interop.setup PROPERTIES
    FIXTURES_SETUP ulog_node LABELS "integration;interop" TIMEOUT 600)
  add_test(NAME ulog.interop.foxglove
           COMMAND node ${_ulog_interop_src}/interop.cjs
                   --tool $<TARGET_FILE:ulog_interop_tool> --modules ${_ulog_interop_dir}/node_modules
                   --data ${SUPERTWIST_ULOG_DATA})
  set_tests_properties(ulog.interop.foxglove PROPERTIES
    FIXTURES_REQUIRED ulog_node LABELS "integration;interop" TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
