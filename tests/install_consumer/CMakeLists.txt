# Tiny projects that use supertwist the way an outside project would: find_package + link.
#   -DCONSUMER=core        find_package(supertwist): the controller alone, needing Eigen only
#   -DCONSUMER=mavlink     find_package(supertwist COMPONENTS mavlink): a signed frame read back
#                          (the package finds nettle for it)
#   -DCONSUMER=experiment  find_package(supertwist COMPONENTS experiment): a scenario flown
cmake_minimum_required(VERSION 3.25)
project(supertwist_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CONSUMER core CACHE STRING "which consumer to build: core, experiment or mavlink")
if(CONSUMER STREQUAL "core")
  find_package(supertwist 0.1 REQUIRED)
  add_executable(consumer main.cpp)
  target_link_libraries(consumer PRIVATE supertwist::core)
elseif(CONSUMER STREQUAL "experiment")
  find_package(supertwist 0.1 REQUIRED COMPONENTS experiment)
  add_executable(consumer experiment_main.cpp)
  target_link_libraries(consumer PRIVATE supertwist::experiment)
elseif(CONSUMER STREQUAL "mavlink")
  find_package(supertwist 0.1 REQUIRED COMPONENTS mavlink)
  add_executable(consumer mavlink_main.cpp)
  target_link_libraries(consumer PRIVATE supertwist::mavlink)
else()
  message(FATAL_ERROR "CONSUMER must be core, experiment or mavlink, not '${CONSUMER}'")
endif()
