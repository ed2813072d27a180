#include "supertwist/control/position_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {
namespace {

constexpr Scalar kDt = 0.005;
const VehicleModel kModel;  // M = 0.8 kg, C_L = 1.2, C_D = 0.04
const Scalar kMg = kModel.mass_kg * kModel.gravity;

ControllerInput hover_input() {
  ControllerInput in;
  in.x_W = Vec3(0.3, -0.2, 1.5);
  in.reference.position = in.x_W;
  return in;
}

TEST(PositionController, HoverEquilibriumCommandsWeightLevelAndNoRates) {
  PositionController c(kModel);
  ASSERT_TRUE(c.update(hover_input(), kDt));
  const ControllerOutput& out = c.output();
  EXPECT_NEAR(out.f_th_N, kMg, 1e-12);
  EXPECT_LT(out.euler_d.norm(), 1e-15);
  EXPECT_LT(out.omega_d_B.norm(), 1e-15);
  EXPECT_LT(out.sigma.norm(), 1e-15);
  // sign(0) = 0: at the equilibrium the integrators do not move.
  EXPECT_LT(c.integrators().norm(), 1e-15);
}

TEST(PositionController, CompensationAddsTheObserverIntegralTerm) {
  PositionController c(kModel);
  ControllerInput in = hover_input();
  in.v1_N = 0.5 - 1.30 * std::sqrt(0.1);  // the observer's v1 for f̂_loss = 0.5, e_v = 0.1 N s
  in.compensation = false;
  ASSERT_TRUE(c.update(in, kDt));
  EXPECT_NEAR(c.output().f_th_N, kModel.mass_kg * c.output().f_nom, 1e-12);  // f_th = M f_nom
  EXPECT_NEAR(c.output().f_th_N, kMg, 1e-12);
  c.reset();
  in.compensation = true;
  ASSERT_TRUE(c.update(in, kDt));
  // (13a): f_th = M f_nom + f̂_loss - alpha sig(e_v) = M f_nom + v1
  EXPECT_NEAR(c.output().f_th_N, kMg + 0.5 - 1.30 * std::sqrt(0.1), 1e-12);
}

TEST(PositionController, TiltFollowsEquations13cAnd13d) {
  // At the reference with a_d = (1, 0, 0): u = (1, 0, g), hand-computed angles.
  PositionController c(kModel);
  ControllerInput in = hover_input();
  in.reference.acceleration = Vec3(1.0, 0.0, 0.0);
  ASSERT_TRUE(c.update(in, kDt));
  const Scalar g = kModel.gravity;
  EXPECT_NEAR(c.output().euler_d.y(), std::atan(1.0 / g), 1e-12);  // theta_d
  EXPECT_NEAR(c.output().euler_d.x(), 0.0, 1e-12);                 // phi_d
  EXPECT_NEAR(c.output().f_nom, std::sqrt(1.0 + g * g), 1e-12);
  // With psi_d = 90 deg the same acceleration needs a roll: phi_d = asin(1 / f_nom), theta_d = 0.
  c.reset();
  in.reference.yaw = kPi / 2;
  in.euler.z() = kPi / 2;
  ASSERT_TRUE(c.update(in, kDt));
  EXPECT_NEAR(c.output().euler_d.x(), std::asin(1.0 / std::sqrt(1.0 + g * g)), 1e-12);
  EXPECT_NEAR(c.output().euler_d.y(), 0.0, 1e-12);
  // In both cases the commanded attitude points the thrust along u: R(Phi_d) e3 f_nom = u.
  const Vec3 thrust_dir = math::rotation_from_euler(c.output().euler_d) * Vec3::UnitZ();
  EXPECT_LT((thrust_dir * c.output().f_nom - c.output().u_W).norm(), 1e-12);
}

TEST(PositionController, SlidingSurfaceFeedForwardAndLawMatchEquations10To12) {
  PositionController c(kModel);
  ControllerInput in;
  in.x_W = Vec3(0.1, -0.05, 1.4);
  in.v_W = Vec3(0.2, 0.1, -0.3);
  in.reference.position = Vec3(0.0, 0.0, 1.5);
  in.reference.velocity = Vec3(0.15, 0.0, 0.0);
  in.reference.acceleration = Vec3(0.0, 0.2, 0.0);
  ASSERT_TRUE(c.update(in, kDt));
  const PositionControllerParams& p = c.params();
  const Vec3 ev = in.v_W - in.reference.velocity, ex = in.x_W - in.reference.position;
  const Vec3 sigma = ev + 4.0 * ex;
  EXPECT_LT((c.output().sigma - sigma).norm(), 1e-15);
  const Scalar speed = in.v_W.norm();
  const Vec3 D = 0.04 * speed * in.v_W;
  const Scalar Lz = 1.2 * speed * speed;
  Vec3 u;
  u.x() = -p.k1.x() * math::sig(sigma.x()) + 0.2 * 0 + in.reference.acceleration.x() + D.x() / 0.8 -
          4 * ev.x();
  u.y() =
      -p.k1.y() * math::sig(sigma.y()) + in.reference.acceleration.y() + D.y() / 0.8 - 4 * ev.y();
  u.z() = -p.k1.z() * math::sig(sigma.z()) + (D.z() + Lz + 0.8 * 9.81) / 0.8 - 4 * ev.z();
  EXPECT_LT((c.output().u_W - u).norm(), 1e-12);
  // (11b) explicit Euler: w_1 = -dt k2 sign(sigma_0).
  const Vec3 w1(-kDt * p.k2.x() * math::sign(sigma.x()), -kDt * p.k2.y() * math::sign(sigma.y()),
                -kDt * p.k2.z() * math::sign(sigma.z()));
  EXPECT_LT((c.integrators() - w1).norm(), 1e-15);
}

TEST(PositionController, BodyRatesFollowEquation14WithWrappedYaw) {
  PositionController c(kModel);
  ControllerInput in = hover_input();
  in.euler = Vec3(0.05, -0.02, kPi - 0.01);
  in.reference.yaw = -kPi + 0.01;  // 0.02 rad away across the +-pi seam
  ASSERT_TRUE(c.update(in, kDt));
  Vec3 err = in.euler - c.output().euler_d;
  err.z() = -0.02;
  const Vec3 expected = -1.0 * math::euler_rate_matrix(in.euler) * err;
  EXPECT_LT((c.output().omega_d_B - expected).norm(), 1e-9);
  EXPECT_LT(std::abs(c.output().omega_d_B.z()), 0.05);  // no 2 pi spin
}

TEST(PositionController, DownwardDemandIsClampedNotFlipped) {
  PositionController c(kModel);
  ControllerInput in = hover_input();
  in.reference.acceleration = Vec3(0.5, 0.0, -20.0);  // u_z = g - 20 < 0
  ASSERT_TRUE(c.update(in, kDt));
  const ControllerOutput& out = c.output();
  EXPECT_TRUE(out.vertical_limited);
  EXPECT_DOUBLE_EQ(out.u_W.z(), c.params().min_vertical_accel);
  EXPECT_TRUE(out.euler_d.allFinite());
  EXPECT_LT(std::abs(out.euler_d.y()), c.params().max_tilt_rad + 1e-12);  // not flipped
  EXPECT_GE(out.f_th_N, c.params().thrust_min_N);
  // u_z exactly 0 is handled the same way.
  c.reset();
  in.reference.acceleration = Vec3(0.0, 0.0, -kModel.gravity);
  ASSERT_TRUE(c.update(in, kDt));
  EXPECT_TRUE(c.output().vertical_limited);
  EXPECT_TRUE(c.output().euler_d.allFinite());
}

TEST(PositionController, TiltIsLimited) {
  PositionController c(kModel);
  ControllerInput in = hover_input();
  in.reference.acceleration = Vec3(50.0, 30.0, 0.0);
  ASSERT_TRUE(c.update(in, kDt));
  const Vec3 z_B = math::rotation_from_euler(c.output().euler_d) * Vec3::UnitZ();
  EXPECT_TRUE(c.output().tilt_limited);
  EXPECT_NEAR(std::acos(z_B.z()), c.params().max_tilt_rad, 1e-9);
}

TEST(PositionController, ThrustLimitFreezesTheIntegratorThatWouldWindUp) {
  PositionControllerParams p;
  p.thrust_max_N = 8.0;  // barely above the weight
  PositionController c(kModel, p);
  ControllerInput in = hover_input();
  in.x_W.z() -= 1.0;  // 1 m below: sigma_z < 0 wants more thrust, w_z would grow
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(c.update(in, kDt));
  EXPECT_TRUE(c.output().thrust_limited);
  EXPECT_DOUBLE_EQ(c.output().f_th_N, 8.0);
  EXPECT_DOUBLE_EQ(c.integrators().z(), 0.0);
  // Without the limit the same error makes w_z grow at k2 per second.
  PositionController free(kModel);
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(free.update(in, kDt));
  EXPECT_NEAR(free.integrators().z(), 100 * kDt * free.params().k2.z(), 1e-12);
}

TEST(PositionController, IntegratorsStayWithinTheirBound) {
  PositionControllerParams p;
  p.w_limit = 0.2;
  PositionController c(kModel, p);
  ControllerInput in = hover_input();
  in.x_W.x() += 0.5;
  for (int k = 0; k < 10000; ++k) ASSERT_TRUE(c.update(in, kDt));
  EXPECT_DOUBLE_EQ(c.integrators().x(), -0.2);
}

TEST(PositionController, NonFiniteInputIsRejectedAndTheLastCommandKept) {
  PositionController c(kModel);
  ControllerInput in = hover_input();
  in.reference.acceleration.x() = 0.7;
  ASSERT_TRUE(c.update(in, kDt));
  const ControllerOutput last = c.output();
  const Vec3 w = c.integrators();
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  for (int field = 0; field < 5; ++field) {
    ControllerInput bad = in;
    switch (field) {
      case 0:
        bad.x_W.y() = nan;
        break;
      case 1:
        bad.v_W.z() = std::numeric_limits<Scalar>::infinity();
        break;
      case 2:
        bad.euler.x() = nan;
        break;
      case 3:
        bad.reference.acceleration.z() = nan;
        break;
      default:
        bad.v1_N = nan;
        break;
    }
    EXPECT_FALSE(c.update(bad, kDt)) << "field " << field;
    EXPECT_EQ(c.output().f_th_N, last.f_th_N);
    EXPECT_EQ(c.output().omega_d_B, last.omega_d_B);
    EXPECT_EQ(c.integrators(), w);
  }
  EXPECT_FALSE(c.update(in, std::numeric_limits<Scalar>::quiet_NaN()));
  // Before any update the held command is hover.
  PositionController fresh(kModel);
  EXPECT_NEAR(fresh.output().f_th_N, kMg, 1e-12);
}

TEST(PositionController, ValidatesParameters) {
  PositionControllerParams p;
  p.lambda.y() = 0.0;
  EXPECT_THROW(PositionController(kModel, p), std::invalid_argument);
  p = {};
  p.thrust_max_N = p.thrust_min_N;
  EXPECT_THROW(PositionController(kModel, p), std::invalid_argument);
  p = {};
  p.min_vertical_accel = 20.0;  // above g
  EXPECT_THROW(PositionController(kModel, p), std::invalid_argument);
}

}  // namespace
}  // namespace supertwist::control
