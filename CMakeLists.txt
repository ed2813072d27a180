cmake_minimum_required(VERSION 3.25)
project(supertwist VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Thrust-loss fault-tolerant flight control for quadrotors (super-twisting observer + controller)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the Python module links the static libraries
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SUPERTWIST_BUILD_TESTS "Build the tests" ON)
option(SUPERTWIST_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(SUPERTWIST_BUILD_APPS "Build the supertwist command-line tool" ON)
option(SUPERTWIST_BUILD_PYTHON "Build the Python package (pybind11 module + plotting)" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# MPI for `mpirun -n P supertwist sweep` (Debian's OpenMPI); without it sweep runs on threads.
option(SUPERTWIST_WITH_MPI "Build supertwist sweep with MPI (OpenMPI)" ON)
if(SUPERTWIST_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(WARNING "SUPERTWIST_WITH_MPI: no MPI found (install libopenmpi-dev); sweep runs without MPI")
  endif()
endif()

if(SUPERTWIST_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# Nothing here reads errno after a math function: without it, std::sqrt is the one IEEE-exact
# instruction (no test and call for a negative argument) and may be vectorised. Results are the
# same bits either way.
add_compile_options(-fno-math-errno)
# Every multiply and add rounds on its own: no a * b + c fused where the target has FMA, so a build
# for such a target gives the default build's bits, and flights stepped in lock-step
# (sim/plant_batch.hpp) stay those flown alone. (The default x86-64 target has no FMA.)
add_compile_options(-ffp-contract=off)
# The library (lib/) builds with warnings as errors on the compilers CI uses (GCC 12, clang 14);
# turn it off to build with a compiler that warns about more.
option(SUPERTWIST_WERROR "Treat compiler warnings as errors in the library (lib/)" ON)

# Sanitizers: -DSUPERTWIST_SANITIZE=address,undefined builds everything instrumented
# (`make sanitize`); any report aborts (no recovery), so a ctest run fails on the first finding.
set(SUPERTWIST_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined (empty: none)")
if(SUPERTWIST_SANITIZE)
  add_compile_options(-fsanitize=${SUPERTWIST_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${SUPERTWIST_SANITIZE})
endif()
# libFuzzer targets in fuzz/ (clang only, `make fuzz`): the library gets coverage instrumentation
# and ASan + UBSan; the fuzzers link libFuzzer's main.
option(SUPERTWIST_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(SUPERTWIST_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/SupertwistHelpers.cmake)
if(SUPERTWIST_BUILD_TESTS)
  add_subdirectory(tests/support)
endif()

add_subdirectory(lib)
if(SUPERTWIST_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SUPERTWIST_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(SUPERTWIST_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(SUPERTWIST_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SUPERTWIST_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- Installable package: find_package(supertwist [COMPONENTS ...]). The component core
# (supertwist::core, the umbrella of math, control, reference, baselines; Eigen only) is always
# there; the others (fault, sim, record, experiment, mavlink, bridge, sitl) are asked for by name
# and bring the components and packages they need (cmake/supertwistConfig.cmake.in) ----
install(DIRECTORY lib/supertwist DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp" PATTERN "test" EXCLUDE)
foreach(component ${SUPERTWIST_COMPONENTS})
  install(EXPORT supertwist_${component}Targets NAMESPACE supertwist::
          FILE supertwist_${component}Targets.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/supertwist)
endforeach()
configure_package_config_file(cmake/supertwistConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/supertwistConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/supertwist)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/supertwistConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/supertwistConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/supertwistConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/supertwist)
