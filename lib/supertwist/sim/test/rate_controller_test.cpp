#include "supertwist/sim/rate_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "supertwist/sim/simulator.hpp"

namespace supertwist::sim {
namespace {

struct StepMetrics {
  Scalar overshoot = 0.0;    // (max - step) / step
  Scalar settling_s = 0.0;   // last time outside the +-5 % band
  Scalar settling2_s = 0.0;  // last time outside the +-2 % band
};

// Rate step of `amplitude` on one axis with the vehicle hovering in the full simulator
// (motor lag, thrust curve, mixer, 1 kHz inner loop), noise off. Reads the TRUE body rate.
StepMetrics rate_step(int axis, Scalar amplitude) {
  SimulatorParams p;
  p.sensors = SensorParams::noiseless();
  const Scalar hover_f = p.vehicle.mass_kg * p.vehicle.gravity / 4.0;
  const State x0 =
      make_state({0, 0, 10}, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Constant(hover_f));
  Simulator sim(p, x0, 1);
  RateSetpoint sp;
  sp.thrust = p.vehicle.hover_thrust();
  sp.omega_B(axis) = amplitude;
  sim.set_setpoint(sp);
  StepMetrics m;
  Scalar peak = 0.0;
  for (int k = 0; k < 400; ++k) {  // 0.4 s
    sim.step();
    const Scalar w = sim.omega()(axis) / amplitude;
    const Scalar t = sim.time();
    peak = std::max(peak, w);
    if (std::abs(w - 1.0) > 0.05) m.settling_s = t;
    if (std::abs(w - 1.0) > 0.02) m.settling2_s = t;
  }
  m.overshoot = peak - 1.0;
  return m;
}

TEST(RateController, RollAndPitchStepSettleWithin100msWithOvershootBelow20Percent) {
  for (int axis : {0, 1}) {
    for (Scalar amp : {1.0, -2.0}) {
      const StepMetrics m = rate_step(axis, amp);
      std::printf(
          "axis %d step %.1f rad/s: overshoot %.1f %%, settling(5%%) %.3f s, settling(2%%) %.3f "
          "s\n",
          axis, amp, 100.0 * m.overshoot, m.settling_s, m.settling2_s);
      EXPECT_LE(m.overshoot, 0.20);
      EXPECT_LE(m.settling_s, 0.100);
    }
  }
}

TEST(RateController, YawStepSettlesWithin100msWithOvershootBelow20Percent) {
  for (Scalar amp : {1.0, -1.0}) {
    const StepMetrics m = rate_step(2, amp);
    std::printf(
        "yaw step %.1f rad/s: overshoot %.1f %%, settling(5%%) %.3f s, settling(2%%) %.3f s\n", amp,
        100.0 * m.overshoot, m.settling_s, m.settling2_s);
    EXPECT_LE(m.overshoot, 0.20);
    EXPECT_LE(m.settling_s, 0.100);
  }
}

TEST(RateController, ProportionalIntegralAndDerivativeTermsMatchHandComputation) {
  RateControllerParams p;
  p.d_cutoff_hz = 1e9;  // effectively unfiltered derivative
  RateController c(p);
  const Scalar dt = 1e-3;
  Vec3 tau = c.update({1.0, 0.0, 0.5}, {0.0, 0.0, 0.0}, dt);
  EXPECT_NEAR(tau.x(), 0.15 * 1.0, 1e-12);  // P only on the first step (I starts at 0, no D)
  EXPECT_NEAR(tau.z(), 0.4 * 0.5, 1e-12);
  const Scalar r = 1.0 / (400.0 * kPi / 180.0);
  const Scalar i_x = (1.0 - r * r) * 0.2 * 1.0 * dt;  // PX4's I reduction for large errors
  tau = c.update({1.0, 0.0, 0.5}, {0.1, 0.0, 0.0}, dt);
  EXPECT_NEAR(tau.x(), 0.15 * 0.9 + i_x - 0.003 * (0.1 / dt), 1e-6);
}

TEST(RateController, IntegratorRespectsLimitAndAntiWindup) {
  RateController c;
  for (int k = 0; k < 100000; ++k) c.update({3.0, 0.0, 0.0}, Vec3::Zero(), 1e-3);
  EXPECT_NEAR(c.integrator().x(), 0.3, 1e-12);  // PX4 MC_RR_INT_LIM
  RateController d;
  MixerOutput sat;
  sat.saturated_positive(0) = true;
  for (int k = 0; k < 1000; ++k) d.update({3.0, 0.0, 0.0}, Vec3::Zero(), 1e-3, &sat);
  EXPECT_EQ(d.integrator().x(), 0.0);  // frozen while the mixer saturates in that direction
  for (int k = 0; k < 1000; ++k) d.update({-3.0, 0.0, 0.0}, Vec3::Zero(), 1e-3, &sat);
  EXPECT_LT(d.integrator().x(), 0.0);  // but may unwind the other way
}

TEST(RateController, NonFiniteInputGivesZeroTorque) {
  RateController c;
  c.update({1.0, 1.0, 1.0}, Vec3::Zero(), 1e-3);
  const Vec3 I = c.integrator();
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Vec3& tau = c.update({nan, 0.0, 0.0}, Vec3::Zero(), 1e-3);
  EXPECT_EQ(tau, Vec3::Zero());
  EXPECT_EQ(c.integrator(), I);
}

}  // namespace
}  // namespace supertwist::sim
