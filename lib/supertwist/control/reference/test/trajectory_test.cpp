#include "supertwist/control/reference/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace supertwist::control {
namespace {

// Central differences of position and velocity must match the analytic derivatives (C^2).
void expect_consistent_derivatives(const Trajectory& traj) {
  const Scalar h = 1e-5;
  for (Scalar t = 0.0; t < 30.0; t += 1.7) {
    const TrajectoryPoint p = traj.sample(t);
    const Vec3 v_fd = (traj.sample(t + h).position - traj.sample(t - h).position) / (2 * h);
    const Vec3 a_fd = (traj.sample(t + h).velocity - traj.sample(t - h).velocity) / (2 * h);
    EXPECT_LT((v_fd - p.velocity).norm(), 1e-8) << "t = " << t;
    EXPECT_LT((a_fd - p.acceleration).norm(), 1e-8) << "t = " << t;
  }
}

TEST(Trajectory, PaperCircle) {
  const CircleTrajectory circle;  // x_d = [cos 0.5t, sin 0.5t, 1.5]
  for (Scalar t : {0.0, 2.0, 13.7}) {
    const TrajectoryPoint p = circle.sample(t);
    EXPECT_NEAR(p.position.x(), std::cos(0.5 * t), 1e-15);
    EXPECT_NEAR(p.position.y(), std::sin(0.5 * t), 1e-15);
    EXPECT_NEAR(p.position.z(), 1.5, 1e-15);
    EXPECT_NEAR(p.velocity.norm(), 0.5, 1e-15);
    EXPECT_NEAR(p.acceleration.norm(), 0.25, 1e-15);
    EXPECT_EQ(p.yaw, 0.0);
  }
  expect_consistent_derivatives(circle);
}

TEST(Trajectory, LemniscateIsAFigureEightWithTheRequestedPeriod) {
  LemniscateParams p;
  p.half_width = 2.0;
  p.period = 16.0;
  const LemniscateTrajectory eight(p);
  EXPECT_LT((eight.sample(0.0).position - p.center).norm(), 1e-12);
  EXPECT_LT((eight.sample(8.0).position - p.center).norm(), 1e-12);  // crosses the centre again
  EXPECT_LT((eight.sample(16.0).position - eight.sample(0.0).position).norm(), 1e-12);
  EXPECT_NEAR(eight.sample(4.0).position.x() - p.center.x(), 2.0, 1e-12);  // widest at T/4
  expect_consistent_derivatives(eight);
}

TEST(Trajectory, HoverIsStill) {
  const HoverTrajectory hover(Vec3(1, 2, 3), 0.4);
  const TrajectoryPoint p = hover.sample(42.0);
  EXPECT_EQ(p.position, Vec3(1, 2, 3));
  EXPECT_EQ(p.velocity, Vec3::Zero());
  EXPECT_EQ(p.acceleration, Vec3::Zero());
  EXPECT_EQ(p.yaw, 0.4);
}

TEST(Trajectory, RejectsBadParameters) {
  CircleParams c;
  c.radius = -1.0;
  EXPECT_THROW(CircleTrajectory{c}, std::invalid_argument);
  LemniscateParams l;
  l.period = 0.0;
  EXPECT_THROW(LemniscateTrajectory{l}, std::invalid_argument);
}

}  // namespace
}  // namespace supertwist::control
