# Fault injection: part of the simulator library, with its own tests.
target_sources(supertwist_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fault_profile.cpp)

supertwist_add_test(fault_test test/fault_profile_test.cpp LIBS supertwist::sim)
