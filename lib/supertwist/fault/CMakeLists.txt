# Fault injection: the paper's thrust fault at the command (additive, effectiveness; abrupt,
# gradual), the compensation window, the per-motor loss beyond the paper, and the injection of the
# command fault into a controller's command (command_injection.hpp).
supertwist_add_library(supertwist_fault fault
  fault_profile.cpp
  command_injection.cpp
  PUBLIC_DEPS supertwist::control)
supertwist_install(supertwist_fault fault)

supertwist_add_test(fault_test test/fault_profile_test.cpp LIBS supertwist::fault)
