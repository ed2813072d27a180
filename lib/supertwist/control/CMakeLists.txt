supertwist_add_test(control_test
  test/thrust_loss_observer_test.cpp
  test/position_controller_test.cpp
  test/thrust_normalizer_test.cpp
  test/trajectory_test.cpp
  test/super_twisting_test.cpp
  test/fault_tolerant_controller_test.cpp
  test/baseline_controllers_test.cpp
  LIBS supertwist::core)
