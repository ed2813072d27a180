// Wind: the exact discretisation of the Dryden filters, the turbulence's variance and correlation
// over a long run against the model's, the low-altitude scales, the gust's shape, determinism, and
// the plant's aerodynamic forces on the air-relative velocity under both lift laws.
#include "supertwist/sim/wind.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "supertwist/sim/quadrotor_model.hpp"
#include "supertwist/sim/simulator.hpp"

namespace supertwist::sim {
namespace {

TEST(DrydenStep, KeepsTheStationaryCovarianceAtEveryStepLength) {
  // The cascade's stationary covariance P = [[1/2, 1/4], [1/4, 1/4]] must satisfy
  // P = Phi P Phi^T + Q_d, and u's unit variance a^2 + (1 - a^2) = 1, for any p dt: both the
  // series (p dt < 0.05) and the closed forms.
  for (const Scalar x : {1e-6, 1e-3, 0.0499, 0.0501, 0.3, 2.0, 10.0}) {
    const Scalar pole = 0.7, dt = x / pole;
    const DrydenStep s = dryden_step(pole, dt);
    Eigen::Matrix2d phi;
    phi << s.a, 0.0, s.phi21, s.a;
    Eigen::Matrix2d P;
    P << 0.5, 0.25, 0.25, 0.25;
    Eigen::Matrix2d Q;
    Q << s.q11, s.q12, s.q12, s.q22;
    const Eigen::Matrix2d next = phi * P * phi.transpose() + Q;
    EXPECT_LT((next - P).cwiseAbs().maxCoeff(), 1e-12) << "p dt " << x;
    EXPECT_NEAR(s.a * s.a + s.u_noise * s.u_noise, 1.0, 1e-14);
    // The Cholesky factor reproduces Q.
    EXPECT_NEAR(s.l11 * s.l11, s.q11, 1e-14);
    EXPECT_NEAR(s.l11 * s.l21, s.q12, 1e-14);
    EXPECT_NEAR(s.l21 * s.l21 + s.l22 * s.l22, s.q22, 1e-14);
  }
}

TEST(DrydenScales, LowAltitudeModelAtTheVehiclesHeight) {
  const Scalar kt = 1852.0 / 3600.0;
  // 1.5 m is below the model's 10 ft: its values at 10 ft.
  const DrydenScales m = low_altitude_dryden(turbulence_w20_mps(TurbulenceLevel::kModerate), 1.5);
  EXPECT_NEAR(m.length_m.z(), 3.048, 1e-9);
  EXPECT_NEAR(m.length_m.x(), 10.0 / std::pow(0.177 + 0.00823, 1.2) * 0.3048, 1e-9);
  EXPECT_NEAR(m.length_m.x(), 23.0, 0.1);
  EXPECT_NEAR(m.sigma_mps.z(), 3.0 * kt, 1e-9);
  EXPECT_NEAR(m.sigma_mps.x(), 3.0 * kt / std::pow(0.18523, 0.4), 1e-9);
  EXPECT_DOUBLE_EQ(m.sigma_mps.x(), m.sigma_mps.y());
  // At 300 ft: L_w = 300 ft, sigma_w = 0.1 W20; light is a third of severe.
  const DrydenScales l = low_altitude_dryden(turbulence_w20_mps(TurbulenceLevel::kLight), 91.44);
  const DrydenScales s = low_altitude_dryden(turbulence_w20_mps(TurbulenceLevel::kSevere), 91.44);
  EXPECT_NEAR(l.length_m.z(), 91.44, 1e-9);
  EXPECT_NEAR(l.sigma_mps.z(), 1.5 * kt, 1e-12);
  EXPECT_NEAR(s.sigma_mps.x() / l.sigma_mps.x(), 3.0, 1e-12);
  EXPECT_EQ(turbulence_w20_mps(TurbulenceLevel::kNone), 0.0);
}

/// Sample variance and autocorrelation at `lag` steps of one series.
struct Stats {
  double var = 0.0;
  double rho = 0.0;
};
Stats stats(const std::vector<double>& x, std::size_t lag) {
  double mean = 0.0;
  for (const double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double c0 = 0.0, cl = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    c0 += (x[i] - mean) * (x[i] - mean);
    if (i + lag < x.size()) cl += (x[i] - mean) * (x[i + lag] - mean);
  }
  return {c0 / static_cast<double>(x.size()), cl / c0};
}

TEST(Wind, TurbulenceVarianceAndCorrelationMatchTheDrydenModel) {
  // Explicit scales; the vehicle at rest in a 5 m/s mean wind along +y, so V = 5 m/s and the
  // u axis is +y, v is -x (to its left), w is +z. 20 000 s at 50 Hz: u's correlation time
  // L_u / V = 4 s gives some 2 500 independent samples, about 3 % on the variance.
  WindParams p;
  p.mean_mps = {0.0, 5.0, 0.0};
  p.turbulence.level = TurbulenceLevel::kExplicit;
  p.turbulence.scales.sigma_mps = {1.0, 2.0, 0.5};
  p.turbulence.scales.length_m = {20.0, 10.0, 3.0};
  Wind wind(p, 42);
  const Scalar dt = 0.02, V = 5.0;
  const std::size_t n = 1'000'000;
  std::vector<double> u(n), v(n), w(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& ww = wind.update(static_cast<Scalar>(i) * dt, dt, 1.5, Vec3::Zero());
    const Vec3 t = ww - p.mean_mps;
    EXPECT_DOUBLE_EQ(t.x(), -wind.turbulence_uvw().y());
    u[i] = t.y();
    v[i] = wind.turbulence_uvw().y();
    w[i] = t.z();
    ASSERT_TRUE(ww.allFinite());
  }
  const Vec3 sigma = p.turbulence.scales.sigma_mps, L = p.turbulence.scales.length_m;
  const std::vector<double>* series[] = {&u, &v, &w};
  for (int c = 0; c < 3; ++c) {
    for (const Scalar xi_over_L : {0.5, 1.0}) {
      const auto lag = static_cast<std::size_t>(std::lround(xi_over_L * L(c) / V / dt));
      const Stats s = stats(*series[c], lag);
      const Scalar xi = static_cast<Scalar>(lag) * dt * V / L(c);  // the lag flown, in L
      const Scalar rho = c == 0 ? std::exp(-xi) : std::exp(-xi) * (1.0 - 0.5 * xi);
      EXPECT_NEAR(std::sqrt(s.var), sigma(c), 0.05 * sigma(c)) << "component " << c;
      EXPECT_NEAR(s.rho, rho, 0.04) << "component " << c << " at xi/L " << xi;
    }
  }
}

TEST(Wind, StatisticsDoNotDependOnTheStepRate) {
  // The exact discretisation: stepping at 1 kHz or 20 Hz gives the same correlation at 1 s.
  WindParams p;
  p.turbulence.level = TurbulenceLevel::kExplicit;
  p.turbulence.scales.sigma_mps = {1.0, 1.0, 1.0};
  p.turbulence.scales.length_m = {2.0, 2.0, 2.0};
  for (const Scalar dt : {0.001, 0.05}) {
    Wind wind(p, 7);
    const auto n = static_cast<std::size_t>(std::lround(4000.0 / dt));
    std::vector<double> u(n), v(n);
    for (std::size_t i = 0; i < n; ++i) {
      wind.update(static_cast<Scalar>(i) * dt, dt, 1.5, Vec3::Zero());  // V: the 1 m/s floor
      u[i] = wind.turbulence_uvw().x();
      v[i] = wind.turbulence_uvw().y();
    }
    const auto lag = static_cast<std::size_t>(std::lround(1.0 / dt));  // xi = 1 m = L / 2
    EXPECT_NEAR(stats(u, lag).rho, std::exp(-0.5), 0.05) << dt;
    EXPECT_NEAR(stats(v, lag).rho, std::exp(-0.5) * 0.75, 0.05) << dt;
  }
}

TEST(Wind, GustRisesToItsAmplitudeAndFallsBackAlongItsDirection) {
  WindParams p;
  p.mean_mps = {1.0, 0.0, 0.0};
  p.gust = {3.0, {0.0, 2.0, 0.0}, 10.0, 4.0};
  Wind wind(p, 1);
  EXPECT_EQ(wind.gust(9.999), 0.0);
  EXPECT_NEAR(wind.gust(12.0), 3.0, 1e-12);
  EXPECT_NEAR(wind.gust(11.0), 1.5, 1e-12);
  EXPECT_NEAR(wind.gust(14.0), 0.0, 1e-12);
  EXPECT_EQ(wind.gust(14.001), 0.0);
  const Vec3 at_peak = wind.update(12.0, 0.001, 1.5, Vec3::Zero());
  EXPECT_NEAR((at_peak - Vec3(1.0, 3.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(wind.update(20.0, 0.001, 1.5, Vec3::Zero()), Vec3(1.0, 0.0, 0.0));
  p.gust.direction.setZero();
  EXPECT_THROW(p.validate(), fields::FieldError);
}

TEST(Wind, SameSeedSameWindAndResetStartsOver) {
  WindParams p;
  p.mean_mps = {2.0, 0.0, 0.0};
  p.turbulence.level = TurbulenceLevel::kModerate;
  Wind a(p, 5), b(p, 5), c(p, 6);
  std::vector<Vec3> first;
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const Vec3 wa = a.update(i * 0.001, 0.001, 1.5, Vec3::Zero());
    EXPECT_EQ(wa, b.update(i * 0.001, 0.001, 1.5, Vec3::Zero()));
    differs = differs || wa != c.update(i * 0.001, 0.001, 1.5, Vec3::Zero());
    first.push_back(wa);
  }
  EXPECT_TRUE(differs);
  a.reset(5);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(a.update(i * 0.001, 0.001, 1.5, Vec3::Zero()), first[i]);
  // Still air: no wind, and the generator untouched.
  Wind still(WindParams{}, 5);
  EXPECT_EQ(still.update(0.0, 0.001, 1.5, Vec3(3.0, 0.0, 0.0)), Vec3::Zero());
}

TEST(QuadrotorModelWind, AeroForcesActOnTheAirRelativeVelocity) {
  VehicleParams vp;
  const QuadrotorModel paper(vp);
  vp.lift = LiftLaw::kHorizontal;
  const QuadrotorModel horizontal(vp);
  const Scalar M = vp.mass_kg, CL = vp.aero.c_lift, CD = vp.aero.c_drag, g = vp.gravity;
  State x = make_state({0, 0, 1.5}, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Zero());
  PlantInput u;
  u.motor_thrust_cmd_N.setZero();
  u.wind_W = {3.0, 0.0, 0.0};  // at rest in a 3 m/s wind: v_a = [-3, 0, 0]
  State xdot;
  for (const QuadrotorModel* m : {&paper, &horizontal}) {
    m->derivative(x, u, xdot);
    EXPECT_NEAR(xdot(kVel), CD * 3.0 * 3.0 / M, 1e-12);  // pushed downwind
    EXPECT_NEAR(xdot(kVel + 2), -CL * 9.0 / M - g, 1e-12);
  }
  // Moving with the wind: no air-relative velocity, no aerodynamic force.
  x.segment<3>(kVel) = u.wind_W;
  paper.derivative(x, u, xdot);
  EXPECT_NEAR(xdot.segment<3>(kVel).norm(), g, 1e-12);
  // Falling at 10 m/s in still air: the paper's law pushes down C_L 100 N more, the horizontal
  // law not at all; drag brakes the fall in both.
  u.wind_W.setZero();
  x.segment<3>(kVel) = Vec3(0.0, 0.0, -10.0);
  paper.derivative(x, u, xdot);
  EXPECT_NEAR(xdot(kVel + 2), (CD * 100.0 - CL * 100.0) / M - g, 1e-12);
  horizontal.derivative(x, u, xdot);
  EXPECT_NEAR(xdot(kVel + 2), CD * 100.0 / M - g, 1e-12);
}

TEST(SimulatorWind, StillAirLeavesTheFlightAsItWasAndWindIsDeterministic) {
  // Open loop at the hover thrust for 1 s, the horizontal lift law: under the paper's, a sinking
  // vehicle's lift pushes it down ever faster, and a gusty second is enough to diverge.
  SimulatorParams p;
  p.vehicle.lift = LiftLaw::kHorizontal;
  const State x0 =
      make_state({0, 0, 1.5}, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Constant(1.962));
  Simulator still(p, x0, 3);
  p.wind.mean_mps = {2.0, 0.0, 0.0};
  p.wind.turbulence.level = TurbulenceLevel::kLight;
  Simulator windy(p, x0, 3), windy2(p, x0, 3);
  const RateSetpoint hover{p.vehicle.hover_thrust(), Vec3::Zero()};
  for (Simulator* s : {&still, &windy, &windy2}) s->set_setpoint(hover);
  for (int i = 0; i < 1000; ++i) {
    still.step();
    windy.step();
    windy2.step();
  }
  EXPECT_EQ(still.wind_velocity(), Vec3::Zero());
  EXPECT_GT(windy.wind_velocity().norm(), 0.0);
  EXPECT_EQ(windy.state(), windy2.state());
  EXPECT_GT(windy.velocity().x(), still.velocity().x() + 0.05);  // blown downwind
  // The sensors' noise is the same stream with and without wind: the gyro's first sample.
  Simulator a(SimulatorParams{}, x0, 9), b(p, x0, 9);
  a.step();
  b.step();
  EXPECT_EQ(a.gyro(), b.gyro());
}

}  // namespace
}  // namespace supertwist::sim
