# Helpers every area's CMakeLists.txt (lib/supertwist/<area>/) uses.

# supertwist_add_test(NAME src.cpp... [LIBS lib...] [LABELS label...])
# One gtest executable per area (its test/ folder), every TEST registered with ctest under the
# labels "unit" and LABELS.
function(supertwist_add_test name)
  if(NOT SUPERTWIST_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} supertwist_test_support GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;${ARG_LABELS}")
endfunction()

# supertwist_add_library(TARGET EXPORT_NAME sources... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One static library per area: the target supertwist_<area>, its alias supertwist::<area> (the
# name the installed package exports), includes rooted at lib/ ("supertwist/<area>/x.hpp"), and
# warnings as errors when SUPERTWIST_WERROR is on.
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
  if(SUPERTWIST_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(SUPERTWIST_SANITIZE)
    # An instrumented static library needs the sanitizer runtime wherever it is linked, also in
    # a project that uses the installed package (install.consumer under `make sanitize`).
    target_link_options(${target} INTERFACE -fsanitize=${SUPERTWIST_SANITIZE})
  endif()
endfunction()

# supertwist_install(TARGET COMPONENT): installs an area's library into the package component
# COMPONENT of find_package(supertwist COMPONENTS ...) -- one export set per component, so that a
# user of one component never needs the dependencies of another (cmake/supertwistConfig.cmake.in).
set(SUPERTWIST_COMPONENTS core fault sim record experiment mavlink ulog learn bridge sitl)
function(supertwist_install target component)
  if(NOT component IN_LIST SUPERTWIST_COMPONENTS)
    message(FATAL_ERROR "supertwist_install(${target}): unknown component ${component}")
  endif()
  install(TARGETS ${target} EXPORT supertwist_${component}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()
