# Two tiny projects that use supertwist the way an outside project would: find_package + link.
#   -DCONSUMER=core        find_package(supertwist): the controller alone, needing Eigen only
#   -DCONSUMER=experiment  find_package(supertwist COMPONENTS experiment): a scenario flown
cmake_minimum_required(VERSION 3.25)
project(supertwist_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CONSUMER core CACHE STRING "which consumer to build: core or experiment")
if(CONSUMER STREQUAL "core")
  find_package(supertwist 0.1 REQUIRED)
  add_executable(consumer main.cpp)
  target_link_libraries(consumer PRIVATE supertwist::core)
elseif(CONSUMER STREQUAL "experiment")
  find_package(supertwist 0.1 REQUIRED COMPONENTS experiment)
  add_executable(consumer experiment_main.cpp)
  target_link_libraries(consumer PRIVATE supertwist::experiment)
else()
  message(FATAL_ERROR "CONSUMER must be core or experiment, not '${CONSUMER}'")
endif()
