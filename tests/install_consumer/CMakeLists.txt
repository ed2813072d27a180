# A tiny project that uses supertwist the way an outside project would: find_package + link.
cmake_minimum_required(VERSION 3.25)
project(supertwist_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(supertwist 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE supertwist::core)
