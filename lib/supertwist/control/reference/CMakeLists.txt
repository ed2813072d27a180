# Reference trajectories the controllers track: hover, the paper's circle, a lemniscate. Each sample
# is a control::TrajectoryPoint (control/measurement.hpp). And the yaw-rate feed-forward of an
# attitude setpoint, from the reference's yaw (yaw_feed_forward.hpp).
supertwist_add_library(supertwist_reference reference
  trajectory.cpp
  PUBLIC_DEPS supertwist::control)
supertwist_install(supertwist_reference core)

supertwist_add_test(reference_test test/trajectory_test.cpp test/yaw_feed_forward_test.cpp
  LIBS supertwist::reference)
