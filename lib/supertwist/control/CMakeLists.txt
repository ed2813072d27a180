# Control: the paper's method on one vehicle step -- the vehicle model, the thrust-loss observer
# (STO), the super-twisting position controller (STC), the thrust normaliser and the
# FaultTolerantController that runs them in order; the fault alarm and the thrust-margin failsafe
# that decide from the estimate; measurement.hpp holds the step's input and output types.
supertwist_add_library(supertwist_control control
  vehicle_model.cpp
  thrust_loss_observer.cpp
  position_controller.cpp
  thrust_normalizer.cpp
  hover_calibration.cpp
  fault_tolerant_controller.cpp
  fault_monitor.cpp
  state_predictor.cpp
  PUBLIC_DEPS supertwist::math)
supertwist_install(supertwist_control core)

supertwist_add_test(control_test
  test/thrust_loss_observer_test.cpp
  test/adaptive_observer_test.cpp
  test/position_controller_test.cpp
  test/thrust_normalizer_test.cpp
  test/super_twisting_test.cpp
  test/fault_tolerant_controller_test.cpp
  test/hover_calibration_test.cpp
  test/fault_monitor_test.cpp
  test/state_predictor_test.cpp
  LIBS supertwist::control supertwist::reference)  # the tests fly reference trajectories
