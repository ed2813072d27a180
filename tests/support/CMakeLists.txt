# Test support shared by every test executable: the heap-allocation counter.
add_library(supertwist_test_support STATIC alloc_counter.cpp)
target_include_directories(supertwist_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
