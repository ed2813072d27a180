# libFuzzer targets, built only with clang and -DSUPERTWIST_FUZZ=ON (`make fuzz`).
# The top-level CMakeLists compiles the whole library with -fsanitize=fuzzer-no-link,address,
# undefined in that configuration, so coverage and the sanitizers reach into the library code.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SUPERTWIST_FUZZ=ON needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

function(supertwist_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_property(GLOBAL APPEND PROPERTY SUPERTWIST_FUZZERS ${name})
endfunction()

supertwist_add_fuzzer(fuzz_controller_step supertwist::core)
if(TARGET supertwist::mavlink)
  supertwist_add_fuzzer(fuzz_mavlink_parser supertwist::mavlink)
  supertwist_add_fuzzer(fuzz_mavlink_frames supertwist::mavlink)
  add_executable(fuzz_seed_tool seed_tool.cpp)
  target_link_libraries(fuzz_seed_tool PRIVATE supertwist::mavlink)
endif()
if(TARGET supertwist::learn)
  supertwist_add_fuzzer(fuzz_ulog_parser supertwist::ulog supertwist::learn)
endif()
if(TARGET supertwist::experiment)
  supertwist_add_fuzzer(fuzz_scenario supertwist::experiment)
endif()

# `cmake --build . --target fuzzers` builds every fuzzer (and nothing else of the project).
get_property(_fuzzers GLOBAL PROPERTY SUPERTWIST_FUZZERS)
add_custom_target(fuzzers DEPENDS ${_fuzzers})
