#include "supertwist/sim/attitude_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "alloc_counter.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/sim/simulator.hpp"

namespace supertwist::sim {
namespace {

constexpr Scalar kDeg = kPi / 180.0;

Quat q_of(Scalar roll, Scalar pitch, Scalar yaw) {
  return math::quaternion_from_euler(Vec3(roll, pitch, yaw));
}

/// Angle between the body z axes of two attitudes [rad].
Scalar tilt_between(const Quat& a, const Quat& b) {
  const Scalar c = (a * Vec3::UnitZ()).dot(b * Vec3::UnitZ());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

/// A hovering simulator (noise off) at 10 m, level, motors at hover thrust.
Simulator hovering_sim(const SimulatorParams& base = {}) {
  SimulatorParams p = base;
  p.sensors = SensorParams::noiseless();
  const Scalar hover_f = p.vehicle.mass_kg * p.vehicle.gravity / 4.0;
  return Simulator(
      p, make_state({0, 0, 10}, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Constant(hover_f)),
      1);
}

TEST(AttitudeController, DefaultsArePx4s) {
  const AttitudeControllerParams p;
  EXPECT_EQ(p.p_gain, Vec3(6.5, 6.5, 2.8));                // MC_ROLL_P, MC_PITCH_P, MC_YAW_P
  EXPECT_EQ(p.yaw_weight, 0.4);                            // MC_YAW_WEIGHT
  EXPECT_NEAR(p.rate_max_radps.x() / kDeg, 220.0, 1e-12);  // MC_ROLLRATE_MAX
  EXPECT_NEAR(p.rate_max_radps.y() / kDeg, 220.0, 1e-12);  // MC_PITCHRATE_MAX
  EXPECT_NEAR(p.rate_max_radps.z() / kDeg, 200.0, 1e-12);  // MC_YAWRATE_MAX
}

TEST(AttitudeController, SmallErrorsAreCorrectedAtThePGains) {
  const AttitudeController c;
  // A small error on each axis alone: omega = P * angle (to first order), the yaw gain undivided
  // in effect (divided by the weight, then the weight applied to the angle).
  const Scalar a = 1e-4;
  EXPECT_NEAR(c.update(Quat::Identity(), q_of(a, 0, 0), 0.0).x(), 6.5 * a, 1e-10);
  EXPECT_NEAR(c.update(Quat::Identity(), q_of(0, a, 0), 0.0).y(), 6.5 * a, 1e-10);
  EXPECT_NEAR(c.update(Quat::Identity(), q_of(0, 0, a), 0.0).z(), 2.8 * a, 1e-10);
  // The sign: a desired roll to the left (positive about x forward) asks a positive roll rate.
  EXPECT_GT(c.update(q_of(0, 0, 1.0), q_of(0.1, 0, 1.0), 0.0).x(), 0.0);
  EXPECT_EQ(c.update(q_of(0.2, -0.1, 2.0), q_of(0.2, -0.1, 2.0), 0.0), Vec3::Zero());
}

TEST(AttitudeController, TiltErrorConvergesInTheSimulator) {
  Simulator sim = hovering_sim();
  const Quat q_d = q_of(15.0 * kDeg, -10.0 * kDeg, 30.0 * kDeg);
  AttitudeSetpoint sp;
  sp.thrust = sim.params().vehicle.hover_thrust();
  sp.q_WB_d = q_d;
  sim.set_attitude_setpoint(sp);
  ASSERT_EQ(sim.setpoint_mode(), SetpointMode::kAttitude);
  Scalar t_tilt = -1.0;             // first time the thrust axis is within 1 deg of the desired one
  for (int k = 0; k < 3000; ++k) {  // 3 s at 1 kHz
    sim.step();
    if (t_tilt < 0.0 && tilt_between(sim.attitude(), q_d) < 1.0 * kDeg) t_tilt = sim.time();
  }
  // PX4's P of 6.5 1/s: a first-order tilt loop of 0.15 s behind the rate loop.
  ASSERT_GT(t_tilt, 0.0);
  EXPECT_LT(t_tilt, 0.8);
  EXPECT_LT(tilt_between(sim.attitude(), q_d), 0.05 * kDeg);
  EXPECT_LT(sim.attitude().angularDistance(q_d), 0.2 * kDeg);  // the yaw too (2.8 1/s), after 3 s
  std::printf("thrust axis within 1 deg after %.3f s\n", t_tilt);
  EXPECT_LT(sim.omega().norm(), 0.01);
}

TEST(AttitudeController, RateLimitsHold) {
  const AttitudeController c;
  const AttitudeControllerParams& p = c.params();
  // Large errors on every axis at once, and a large feed-forward, from many attitudes.
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<Scalar> u(-kPi, kPi);
  int saturated = 0;
  for (int i = 0; i < 2000; ++i) {
    const Quat q = q_of(u(gen), u(gen) / 2, u(gen));
    const Quat qd = q_of(u(gen), u(gen) / 2, u(gen));
    const Vec3 w = c.update(q, qd, 50.0 * u(gen));
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(std::abs(w(a)), p.rate_max_radps(a));
      if (std::abs(w(a)) == p.rate_max_radps(a)) ++saturated;
    }
  }
  EXPECT_GT(saturated, 1000);  // the limits were reached, not merely never approached
  // Other limits are honoured too.
  AttitudeControllerParams slow;
  slow.rate_max_radps = Vec3(30.0, 40.0, 10.0) * kDeg;
  const Vec3 w = AttitudeController(slow).update(Quat::Identity(), q_of(1.0, -1.0, 2.0), 0.0);
  EXPECT_NEAR(std::abs(w.x()), 30.0 * kDeg, 1e-15);
  EXPECT_NEAR(std::abs(w.y()), 40.0 * kDeg, 1e-15);
  EXPECT_NEAR(std::abs(w.z()), 10.0 * kDeg, 1e-15);
}

/// How fast the rate omega_B (at attitude q) turns the thrust axis towards q_d's [rad/s].
Scalar tilt_closing_rate(const Quat& q, const Quat& q_d, const Vec3& omega_B) {
  const Vec3 e_z = q * Vec3::UnitZ();
  const Vec3 e_z_d = q_d * Vec3::UnitZ();
  const Vec3 e_z_dot = q * omega_B.cross(Vec3::UnitZ());  // d/dt of the body z axis, world
  const Vec3 toward = (e_z_d - e_z.dot(e_z_d) * e_z).normalized();
  return e_z_dot.dot(toward);
}

TEST(AttitudeController, YawWeightGivesRollAndPitchPriority) {
  // A 20 deg tilt error together with a 120 deg yaw error, from level.
  const Quat q = Quat::Identity();
  const Quat q_d = q_of(20.0 * kDeg, 0.0, 120.0 * kDeg);
  const Quat q_tilt_only(Eigen::AngleAxis<Scalar>(20.0 * kDeg, q_d * Vec3::UnitX()));
  ASSERT_NEAR(tilt_between(q_tilt_only, q_d), 0.0, 1e-12);  // the same thrust direction
  AttitudeControllerParams full;
  full.yaw_weight = 1.0;  // no priority: the full quaternion error
  const AttitudeController px4, no_priority(full);
  const Scalar tilt_only = tilt_closing_rate(q, q_d, px4.update(q, q_tilt_only, 0.0));
  const Scalar weighted = tilt_closing_rate(q, q_d, px4.update(q, q_d, 0.0));
  const Scalar unweighted = tilt_closing_rate(q, q_d, no_priority.update(q, q_d, 0.0));
  // PX4's weight: the thrust axis closes nearly as fast as with no yaw error at all; without the
  // weighting the yaw error takes a large part of the command.
  EXPECT_GT(tilt_only, 6.5 * 2.0 * std::sin(10.0 * kDeg) * 0.99);  // P 2 sin(20 deg / 2)
  EXPECT_GT(weighted, 0.85 * tilt_only);
  EXPECT_LT(unweighted, 0.7 * weighted);
  // Weight 0: yaw is not corrected at all, only the thrust direction.
  AttitudeControllerParams none;
  none.yaw_weight = 0.0;
  const Vec3 w0 = AttitudeController(none).update(q_of(0, 0, 0), q_of(0, 0, 1.0), 0.0);
  EXPECT_NEAR(w0.norm(), 0.0, 1e-15);
  const Vec3 w1 = px4.update(q_of(0, 0, 0), q_of(0, 0, 1.0), 0.0);
  EXPECT_NEAR(w1.z(), 2.8 * 2.0 * std::sin(0.4 * 0.5) / 0.4, 1e-12);  // MC_YAW_P / weight
}

TEST(AttitudeController, YawRateFeedForwardAdds) {
  const AttitudeController c;
  // No error: the output is the world yaw rate seen in the body, R^T e_z r.
  const Quat tilted = q_of(30.0 * kDeg, 0.0, 0.7);
  const Vec3 ff = c.update(tilted, tilted, 1.5);
  EXPECT_NEAR(ff.x(), 0.0, 1e-12);
  EXPECT_NEAR(ff.y(), 1.5 * std::sin(30.0 * kDeg), 1e-12);
  EXPECT_NEAR(ff.z(), 1.5 * std::cos(30.0 * kDeg), 1e-12);
  // With an error it adds to the feedback (below the limits).
  const Quat q_d = q_of(25.0 * kDeg, 4.0 * kDeg, 0.75);
  EXPECT_LT(
      (c.update(tilted, q_d, 0.4) - c.update(tilted, q_d, 0.0) - c.update(tilted, tilted, 0.4))
          .norm(),
      1e-12);
  // A NaN feed-forward is none, as PX4 treats a NaN yaw_sp_move_rate.
  EXPECT_EQ(c.update(tilted, q_d, std::numeric_limits<Scalar>::quiet_NaN()),
            c.update(tilted, q_d, 0.0));
  // In the simulator, a yaw-rate feed-forward with the desired yaw moving along turns the vehicle
  // at that rate with a smaller lag than without it.
  auto lag = [](Scalar feed_forward) {
    Simulator sim = hovering_sim();
    const Scalar rate = 0.5;  // rad/s
    AttitudeSetpoint sp;
    sp.thrust = sim.params().vehicle.hover_thrust();
    Scalar worst = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const Scalar yaw_d = rate * sim.time();
      sp.q_WB_d = q_of(0.0, 0.0, yaw_d);
      sp.yaw_rate_ff = feed_forward;
      sim.set_attitude_setpoint(sp);
      sim.step();
      if (sim.time() > 2.0) worst = std::max(worst, std::abs(yaw_d - sim.euler().z()));
    }
    return worst;
  };
  const Scalar with = lag(0.5), without = lag(0.0);
  EXPECT_LT(with, 0.3 * without) << with << " vs " << without;
}

TEST(AttitudeController, FiniteAllocationFreeAndRejectsNonFinite) {
  const AttitudeController c;
  const Scalar big = std::numeric_limits<Scalar>::max();
  const Scalar tiny = std::numeric_limits<Scalar>::denorm_min();
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<Scalar> u(-1.0, 1.0);
  const test::AllocationCounter allocations;
  for (int i = 0; i < 5000; ++i) {
    const Scalar scale = i % 3 == 0 ? big : (i % 3 == 1 ? tiny : 1.0);
    const Quat q(u(gen) * scale, u(gen) * scale, u(gen) * scale, u(gen) * scale);
    const Quat qd(u(gen), u(gen), u(gen), u(gen));
    const Vec3 w = c.update(q, qd, u(gen) * (i % 2 == 0 ? big : 1.0));
    ASSERT_TRUE(w.allFinite()) << i;
    ASSERT_LE(w.cwiseAbs().maxCoeff(), 220.0 * kDeg);
  }
  // Exactly opposite thrust axes (a half turn about x): the full attitude is used, finite.
  EXPECT_TRUE(c.update(Quat::Identity(), q_of(kPi, 0.0, 0.0), 0.0).allFinite());
  EXPECT_GT(c.update(Quat::Identity(), q_of(kPi, 0.0, 0.0), 0.0).norm(), 1.0);
  // A zero or non-finite attitude: zero rates.
  EXPECT_EQ(c.update(Quat(0, 0, 0, 0), Quat::Identity(), 0.0), Vec3::Zero());
  EXPECT_EQ(c.update(Quat::Identity(), Quat(nan, 0, 0, 0), 0.0), Vec3::Zero());
  EXPECT_EQ(c.update(Quat(inf, 0, 0, 0), Quat::Identity(), 0.0), Vec3::Zero());
  EXPECT_EQ(allocations.count(), 0u);

  // The simulator ignores a non-finite or zero attitude setpoint and keeps the last one.
  Simulator sim = hovering_sim();
  AttitudeSetpoint sp;
  sp.thrust = 0.3;
  sp.q_WB_d = Quat(2.0, 0.0, 0.0, 0.0);  // any non-zero norm: normalised
  sim.set_attitude_setpoint(sp);
  EXPECT_EQ(sim.attitude_setpoint().q_WB_d.coeffs(), Quat::Identity().coeffs());
  AttitudeSetpoint bad = sp;
  bad.q_WB_d = Quat(0, 0, 0, 0);
  sim.set_attitude_setpoint(bad);
  bad = sp;
  bad.q_WB_d = q_of(0.5, 0, 0);
  bad.yaw_rate_ff = nan;
  sim.set_attitude_setpoint(bad);
  bad.yaw_rate_ff = 0.0;
  bad.thrust = inf;
  sim.set_attitude_setpoint(bad);
  EXPECT_EQ(sim.attitude_setpoint().q_WB_d.coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(sim.setpoint().thrust, 0.3);
  // A step in attitude mode allocates nothing either.
  const test::AllocationCounter sim_allocations;
  for (int k = 0; k < 500; ++k) {
    sp.q_WB_d = q_of(0.01 * k, 0.0, 0.0);
    sim.set_attitude_setpoint(sp);
    sim.step();
  }
  EXPECT_EQ(sim_allocations.count(), 0u);
}

TEST(AttitudeController, ParametersAreChecked) {
  auto error_of = [](const AttitudeControllerParams& p) -> std::string {
    try {
      p.validate();
    } catch (const fields::FieldError& e) {
      return e.what();
    }
    return "";
  };
  AttitudeControllerParams p;
  EXPECT_EQ(error_of(p), "");
  p.yaw_weight = 1.5;
  EXPECT_EQ(error_of(p).rfind("attitude_controller.yaw_weight: 1.5 is out of range", 0), 0u)
      << error_of(p);
  p = {};
  p.p_gain.z() = -1.0;
  EXPECT_EQ(error_of(p).rfind("attitude_controller.p[2]", 0), 0u) << error_of(p);
  p = {};
  p.rate_max_radps.x() = 0.0;
  EXPECT_EQ(error_of(p).rfind("attitude_controller.rate_max_deg[0]", 0), 0u) << error_of(p);
  EXPECT_THROW(AttitudeController{p}, fields::FieldError);
  SimulatorParams sp;
  sp.attitude = p;
  EXPECT_THROW(sp.validate(), fields::FieldError);
}

TEST(AttitudeController, RatesModeIsUntouchedByTheAttitudeLoop) {
  // Two simulators flown through the same body-rate setpoints, one of them given an attitude
  // setpoint first (and switched back): the second flies rates exactly like the first.
  Simulator a = hovering_sim(), b = hovering_sim();
  AttitudeSetpoint att;
  att.thrust = 0.5;
  att.q_WB_d = q_of(0.3, 0.0, 0.0);
  b.set_attitude_setpoint(att);
  RateSetpoint sp;
  sp.thrust = a.params().vehicle.hover_thrust();
  sp.omega_B = Vec3(0.2, -0.1, 0.3);
  a.set_setpoint(sp);
  b.set_setpoint(sp);
  EXPECT_EQ(b.setpoint_mode(), SetpointMode::kRates);
  for (int k = 0; k < 500; ++k) {
    a.step();
    b.step();
  }
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(b.setpoint().omega_B, sp.omega_B);
  // A non-finite rate setpoint does not switch an attitude-mode simulator back to rates.
  b.set_attitude_setpoint(att);
  RateSetpoint bad = sp;
  bad.omega_B.x() = std::numeric_limits<Scalar>::quiet_NaN();
  b.set_setpoint(bad);
  EXPECT_EQ(b.setpoint_mode(), SetpointMode::kAttitude);
}

}  // namespace
}  // namespace supertwist::sim
