# supertwist_add_test(NAME src.cpp... [LIBS lib...] [LABELS label...])
# One gtest executable per test file, every TEST registered with ctest.
function(supertwist_add_test name)
  if(NOT SUPERTWIST_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} supertwist_test_support GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;${ARG_LABELS}")
endfunction()

# supertwist_add_library(NAME EXPORT_NAME sources... [DEPS ...])
function(supertwist_add_library target export_name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${target} STATIC ${ARG_UNPARSED_ARGUMENTS})
  add_library(supertwist::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name} OUTPUT_NAME ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/lib>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  if(SUPERTWIST_SANITIZE)
    # An instrumented static library needs the sanitizer runtime wherever it is linked, also in
    # a project that uses the installed package (install.consumer under `make sanitize`).
    target_link_options(${target} INTERFACE -fsanitize=${SUPERTWIST_SANITIZE})
  endif()
endfunction()
