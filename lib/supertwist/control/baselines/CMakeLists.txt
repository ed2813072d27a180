# The outer-loop controllers behind one interface (OuterLoopController, ControllerKind and the
# factory make_outer_loop_controller): the paper's stc-sto and stc-only, and the baselines it is
# compared with, cascaded-pid (PX4's position controller) and inertial-sto (Remark 2).
supertwist_add_library(supertwist_baselines baselines
  outer_loop_controller.cpp
  cascaded_pid_controller.cpp
  inertial_sto_controller.cpp
  PUBLIC_DEPS supertwist::control)
supertwist_install(supertwist_baselines core)

supertwist_add_test(baselines_test test/baseline_controllers_test.cpp
  LIBS supertwist::baselines supertwist::reference)  # the tests fly reference trajectories
