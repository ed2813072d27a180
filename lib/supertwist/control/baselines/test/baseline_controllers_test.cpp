// The baselines: PX4-style cascaded PID and the inertial-frame super-twisting
// observer, plus the factory that builds every outer controller.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "supertwist/control/baselines/cascaded_pid_controller.hpp"
#include "supertwist/control/baselines/inertial_sto_controller.hpp"
#include "supertwist/control/reference/trajectory.hpp"
#include "supertwist/math/rotation.hpp"

namespace supertwist::control {
namespace {

constexpr Scalar kDt = 0.005;

TEST(CascadedPid, HoverAtTheReferenceCommandsHoverThrustLevelAndNoRates) {
  CascadedPidController pid({}, {});
  Measurement y;
  y.x_W = Vec3(0.2, -0.1, 1.5);
  const HoverTrajectory hover(y.x_W);
  ASSERT_TRUE(pid.update(y, hover.sample(0.0), true, kDt));
  EXPECT_NEAR(pid.command().thrust_norm, 0.8 * kGravity / 28.0, 1e-12);
  EXPECT_NEAR(pid.command().f_th_N, 0.8 * kGravity, 1e-9);
  EXPECT_LT(pid.command().omega_d_B.norm(), 1e-12);
  EXPECT_LT(pid.command().euler_d.norm(), 1e-12);
  EXPECT_FALSE(pid.estimates_thrust_loss());
}

TEST(CascadedPid, PositionAndVelocityGainsAreThePx4Cascade) {
  // 1 m below the set-point at rest: v_sp,z = K_pos,z * 1 = 1 m/s, a_sp,z = K_vel,z * 1 = 4 m/s^2
  // on the first step (integral and D still zero), so T = (4 + g) hover / g.
  CascadedPidController pid({}, {});
  Measurement y;
  y.x_W = Vec3(0, 0, 0.5);
  ASSERT_TRUE(pid.update(y, HoverTrajectory(Vec3(0, 0, 1.5)).sample(0.0), true, kDt));
  const Scalar hover = 0.8 * kGravity / 28.0;
  EXPECT_NEAR(pid.command().thrust_norm, (4.0 + kGravity) * hover / kGravity, 1e-12);
  // The velocity error was integrated for the next step.
  EXPECT_NEAR(pid.integral().z(), 1.0 * kDt, 1e-15);
}

TEST(CascadedPid, TiltIsLimitedAndTheHorizontalIntegratorFrozen) {
  CascadedPidController pid({}, {});
  Measurement y;
  y.x_W = Vec3(-50.0, 0, 1.5);  // 50 m behind: saturating horizontal demand
  const HoverTrajectory hover(Vec3(0, 0, 1.5));
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(pid.update(y, hover.sample(0.0), true, kDt));
  const Vec3 z_B = math::rotation_from_euler(pid.command().euler_d) * Vec3::UnitZ();
  EXPECT_NEAR(std::acos(z_B.z()), 45.0 * kPi / 180.0, 1e-9);
  EXPECT_DOUBLE_EQ(pid.integral().x(), 0.0);
}

TEST(CascadedPid, RejectsNonFiniteInputKeepingTheCommand) {
  CascadedPidController pid({}, {});
  Measurement y;
  const HoverTrajectory hover(Vec3(0, 0, 1.5));
  ASSERT_TRUE(pid.update(y, hover.sample(0.0), true, kDt));
  const Command last = pid.command();
  y.v_W.x() = std::numeric_limits<Scalar>::quiet_NaN();
  EXPECT_FALSE(pid.update(y, hover.sample(0.0), true, kDt));
  EXPECT_EQ(pid.command().thrust_norm, last.thrust_norm);
}

TEST(InertialObserver, EstimatesATiltedThrustLossAsAVectorAlongTheThrustAxis) {
  // Constant tilt, true thrust f_th - f_loss along R e3, a simple vertical damper. The observer
  // must find d = R e3 f_loss in the inertial frame, i.e. f_loss again in body z.
  const VehicleModel m;
  InertialDisturbanceObserver obs(m, {});
  const Vec3 euler(0.04, -0.03, 0.3);  // small: the vehicle drifts sideways for the 4 s
  const Mat3 R = math::rotation_from_euler(euler);
  const Scalar f_loss = 0.8;
  Vec3 v = Vec3::Zero();
  Scalar f_prev = m.mass_kg * m.gravity / R(2, 2);
  for (int k = 0; k < 800; ++k) {
    ASSERT_TRUE(obs.update(v, euler, f_prev, kDt)) << "t = " << k * kDt << " v = " << v.transpose();
    const Scalar f_th =
        (m.mass_kg * (m.gravity - 2.0 * v.z()) + math::aero_force_W(v, m.aero).z()) / R(2, 2);
    for (int j = 0; j < 50; ++j) {  // fine Euler of the truth
      const Vec3 a = (R.col(2) * (f_th - f_loss) - math::aero_force_W(v, m.aero)) / m.mass_kg -
                     Vec3(0, 0, m.gravity);
      v += kDt / 50 * a;
    }
    f_prev = f_th;
  }
  const Vec3 d = obs.estimate_N();
  EXPECT_LT((d - R.col(2) * f_loss).norm(), 0.02);
  EXPECT_NEAR((R.transpose() * d).z(), f_loss, 0.02);
}

TEST(OuterLoopControllers, FactoryBuildsEveryKindAndNoneAllocatesInAStep) {
  const CircleTrajectory circle;
  for (ControllerKind k : {ControllerKind::kStcSto, ControllerKind::kStcOnly,
                           ControllerKind::kCascadedPid, ControllerKind::kInertialSto}) {
    const std::unique_ptr<OuterLoopController> c = make_outer_loop_controller(k, {}, {});
    EXPECT_EQ(c->kind(), k);
    Measurement y;
    y.x_W = Vec3(1.0, 0.0, 1.45);
    y.v_W = Vec3(0.0, 0.5, 0.0);
    ASSERT_TRUE(c->update(y, circle.sample(0.0), true, kDt)) << controller_kind_name(k);
    const test::AllocationCounter allocations;
    for (int i = 1; i < 500; ++i) {
      y.x_W.z() += 1e-4;
      c->update(y, circle.sample(i * kDt), true, kDt);
    }
    EXPECT_EQ(allocations.count(), 0u) << controller_kind_name(k);
    EXPECT_TRUE(std::isfinite(c->command().f_th_N) && c->command().omega_d_B.allFinite());
  }
  EXPECT_STREQ(controller_kind_name(ControllerKind::kInertialSto), "inertial-sto");
}

TEST(OuterLoopControllers, StcOnlyNeverCompensates) {
  const std::unique_ptr<OuterLoopController> c =
      make_outer_loop_controller(ControllerKind::kStcOnly, {}, {});
  Measurement y;
  y.x_W = Vec3(0, 0, 1.5);
  const HoverTrajectory hover(y.x_W);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(c->update(y, hover.sample(0.0), true, kDt));
  EXPECT_FALSE(c->command().compensation);
}

}  // namespace
}  // namespace supertwist::control
