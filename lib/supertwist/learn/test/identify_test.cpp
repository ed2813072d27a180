// Identifying the hover thrust, C_L and C_D of (1b): synthetic flights of (1b) with known values,
// a hover that cannot give lift and drag, the simulator's circle and lemniscate (the plant's
// values are the answer), and the shipped PX4 hop.
#include "supertwist/learn/identify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "supertwist/experiment/closed_loop.hpp"
#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/math/rotation.hpp"

namespace supertwist::learn {
namespace {

struct Truth {
  Scalar hover = 0.35;
  Scalar c_lift = 1.0;  // [N s^2/m^2]
  Scalar c_drag = 0.05;
  Scalar mass = 0.8;
  Scalar tau = 0.025;  // motor lag [s]
};

/// A flight of (1b) itself: a horizontal acceleration of amplitude `accel` [m/s^2] swinging at two
/// frequencies, with a horizontal and vertical speed feedback, as the thrust direction and a thrust
/// command (sent and logged at 1 kHz, through the motors' lag tau), integrated at 1 kHz; the state
/// and attitude logged at 100 Hz, the velocity with white noise `noise` [m/s].
FlightData synthetic(const Truth& k, Scalar accel, Scalar noise, Scalar seconds = 60.0) {
  FlightData d;
  d.source = "synthetic";
  d.format = "test";
  std::mt19937_64 gen(42);
  std::normal_distribution<Scalar> n(0.0, 1.0);
  const Scalar g = kGravity, dt = 1e-3;
  Vec3 x(0.0, 0.0, 1.5), v = Vec3::Zero();
  Scalar motor = k.hover;
  const auto steps = static_cast<long>(std::lround(seconds / dt));
  for (long i = 0; i <= steps; ++i) {
    const Scalar t = static_cast<Scalar>(i) * dt;
    const Vec3 want(accel * std::sin(1.1 * t) - 0.5 * v.x(),
                    accel * std::sin(0.7 * t + 1.0) - 0.5 * v.y(),
                    g - 0.8 * v.z() - 0.5 * (x.z() - 1.5) + k.c_lift / k.mass * v.squaredNorm());
    const Vec3 b = want / want.norm();
    const Scalar cmd = k.hover * want.norm() / g;
    d.thrust.push(t, t, cmd);
    if (i % 10 == 0) {  // a 100 Hz sample
      d.position_W.push(t, t, x);
      d.velocity_W.push(t, t, v + noise * Vec3(n(gen), n(gen), n(gen)));
      d.euler.push(t, t, {std::asin(-b.y()), std::atan2(b.x(), b.z()), 0.0});  // ZYX, yaw 0
      d.omega_B.push(t, t, Vec3::Zero());
    }
    // (1b) with T = motor M g / h; the motor lag exact over the step.
    const Vec3 a = g / k.hover * motor * b - k.c_drag / k.mass * v.norm() * v -
                   Vec3(0.0, 0.0, k.c_lift / k.mass * v.squaredNorm() + g);
    x += dt * v + 0.5 * dt * dt * a;
    v += dt * a;
    motor = cmd + (motor - cmd) * std::exp(-dt / k.tau);
  }
  d.end_s = seconds;
  d.airborne.push_back({0.0, seconds, false});
  return d;
}

std::string message_of(const FlightData& d, const IdentifyOptions& o) {
  try {
    (void)identify(d, o);
  } catch (const DataError& e) {
    return e.what();
  }
  return "";
}

TEST(Identify, RecoversHoverLiftAndDragOfANoisyFlightOf1b) {
  const Truth k;
  const FlightData d = synthetic(k, 2.5, 0.01);
  IdentifyOptions o;
  o.mass_kg = k.mass;
  const IdentifyResult r = identify(d, o);
  EXPECT_TRUE(r.aero_fitted);
  EXPECT_GT(r.max_horizontal_speed, 1.0);
  EXPECT_NEAR(r.hover.value, k.hover, 0.002 * k.hover);
  EXPECT_NEAR(r.c_lift.value, k.c_lift, 0.02 * k.c_lift);
  EXPECT_NEAR(r.c_drag.value, k.c_drag, 0.05 * k.c_drag);
  // The intervals cover the truth and are not vacuous.
  EXPECT_LT(std::abs(r.hover.value - k.hover), r.hover.ci95);
  EXPECT_LT(std::abs(r.c_lift.value - k.c_lift), r.c_lift.ci95);
  EXPECT_LT(std::abs(r.c_drag.value - k.c_drag), r.c_drag.ci95);
  EXPECT_LT(r.c_drag.ci95, 0.2 * k.c_drag);
  EXPECT_LT(r.hover.ci95, 0.01 * k.hover);
  // 0.25 s windows of 26 samples sharing none: 60 s / 0.26 s.
  EXPECT_EQ(r.windows, 230U);
  EXPECT_EQ(r.dropped_windows, 0U);
  // The residual is the noise of two velocity samples: sqrt(2) 0.01 m/s.
  EXPECT_NEAR(r.residual_rms, std::sqrt(2.0) * 0.01, 0.002);
  EXPECT_LT(r.condition, 100.0);
}

TEST(Identify, TheMotorLagMatters) {
  // Without noise the fit with the true lag is nearly exact; ignoring the lag biases it.
  Truth k;
  k.tau = 0.08;
  const FlightData d = synthetic(k, 2.5, 0.0);
  IdentifyOptions o;
  o.mass_kg = k.mass;
  o.motor_lag_s = 0.08;
  const IdentifyResult lagged = identify(d, o);
  EXPECT_NEAR(lagged.c_drag.value, k.c_drag, 0.01 * k.c_drag);
  EXPECT_NEAR(lagged.c_lift.value, k.c_lift, 0.002 * k.c_lift);
  EXPECT_NEAR(lagged.hover.value, k.hover, 2e-4 * k.hover);
  o.motor_lag_s = 0.0;
  const IdentifyResult raw = identify(d, o);
  EXPECT_GT(raw.residual_rms, 3.0 * lagged.residual_rms);
}

TEST(Identify, AHoverGivesTheHoverThrustButNotLiftAndDrag) {
  const Truth k;
  const FlightData d = synthetic(k, 0.0, 0.01);  // level: no horizontal motion at all
  IdentifyOptions o;
  const std::string why = message_of(d, o);
  EXPECT_NE(why.find("C_L and C_D are not identifiable from this log: it has no horizontal "
                     "manoeuvre (max horizontal speed 0"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("--only hover"), std::string::npos) << why;
  EXPECT_EQ(why.find('\n'), std::string::npos);
  o.fit = IdentifyFit::kHoverOnly;
  o.known_aero = {k.c_lift, k.c_drag};
  const IdentifyResult r = identify(d, o);
  EXPECT_FALSE(r.aero_fitted);
  EXPECT_NEAR(r.hover.value, k.hover, 0.002 * k.hover);
  EXPECT_TRUE(std::isnan(r.c_lift.ci95));
  EXPECT_DOUBLE_EQ(r.c_lift.value, k.c_lift);
  const std::string frag = identification_fragment(r);
  EXPECT_NE(frag.find("thrust:\n  hover: 0.35"), std::string::npos) << frag;
  EXPECT_EQ(frag.find("\nmodel:"), std::string::npos) << frag;
}

TEST(Identify, RefusesACoefficientItCannotTellFromZero) {
  // A gentle manoeuvre (about 0.6 m/s) in noisy velocities: the drag is lost in the noise.
  const FlightData d = synthetic(Truth{}, 0.5, 0.05);
  IdentifyOptions o;
  const std::string why = message_of(d, o);
  EXPECT_NE(why.find("synthetic: C_D is not identifiable from this log: "), std::string::npos)
      << why;
  EXPECT_NE(why.find("(its 95 % interval includes zero)"), std::string::npos) << why;
}

TEST(Identify, RefusesTooLittleFlight) {
  const FlightData d = synthetic(Truth{}, 2.5, 0.0, 3.0);
  IdentifyOptions o;
  o.min_windows = 20;
  const std::string why = message_of(d, o);
  EXPECT_NE(why.find("too little usable flight: 11 windows of 0.25 s (at least 20 needed)"),
            std::string::npos)
      << why;
  FlightData none = d;
  none.airborne.clear();
  EXPECT_NE(message_of(none, IdentifyOptions{}).find("no airborne flight"), std::string::npos);
}

TEST(Identify, DropsWindowsWithAGapOrANonFiniteSample) {
  FlightData d = synthetic(Truth{}, 2.5, 0.0);
  // Remove 1 s of samples after 20 s and poison one at 40 s.
  Samples<Vec3> v, x;
  for (std::size_t i = 0; i < d.velocity_W.size(); ++i) {
    const Scalar t = d.velocity_W.sample_s[i];
    if (t > 20.0 && t < 21.0) continue;
    Vec3 vi = d.velocity_W.value[i];
    if (std::abs(t - 40.0) < 1e-9) vi.x() = std::nan("");
    v.push(t, t, vi);
    x.push(t, t, d.position_W.value[i]);
  }
  d.velocity_W = v;
  d.position_W = x;
  IdentifyOptions o;
  const IdentifyResult r = identify(d, o);
  EXPECT_EQ(r.dropped_windows, 2U);
  EXPECT_NEAR(r.hover.value, 0.35, 1e-3);
  EXPECT_NEAR(r.c_drag.value, 0.05, 0.05 * 0.05);
}

// The target: flights of the simulator, whose plant the fit must find. The log.csv state columns
// are the true state (no sensor noise); its thrust is the command, normalised with thrust.hover.
// sensed_flight() below takes what the mocap measured instead.
IdentifyResult identify_flight(const experiment::Scenario& s, const std::string& name) {
  const experiment::RunResult run = experiment::run_scenario(s);
  EXPECT_FALSE(run.summary.crash.has_value());
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("identify_test_" + name)).string();
  experiment::write_run_results(dir, s, run.log, run.summary, false);
  const auto& c = s.config.controller;
  LogCsvThrust th;
  th.hover_thrust = c.normalizer.hover_thrust;
  th.min_thrust = c.normalizer.min_thrust;
  th.max_thrust = c.normalizer.max_thrust;
  th.weight_N = c.model.mass_kg * c.model.gravity;
  const FlightData d = load_log_csv(dir + "/log.csv", th);
  std::filesystem::remove_all(dir);
  IdentifyOptions o;
  o.mass_kg = c.model.mass_kg;
  o.motor_lag_s = s.config.sim.vehicle.motor_time_constant_s;
  return identify(d, o);
}

TEST(IdentifySimulated, PaperCircleGivesThePlantsHoverLiftAndDrag) {
  const experiment::Scenario s =
      experiment::parse_scenario(experiment::embedded_scenario_text("nominal"), "nominal");
  const sim::VehicleParams& plant = s.config.sim.vehicle;
  const IdentifyResult r = identify_flight(s, "circle");
  EXPECT_NEAR(r.hover.value, plant.hover_thrust(), 0.01 * plant.hover_thrust());
  EXPECT_NEAR(r.c_lift.value, plant.aero.c_lift, 0.05 * plant.aero.c_lift);
  EXPECT_NEAR(r.c_drag.value, plant.aero.c_drag, 0.05 * plant.aero.c_drag);
}

TEST(IdentifySimulated, LemniscateWithAMisconfiguredHoverGivesThePlantsValues) {
  // Not the defaults: a heavier vehicle with weaker motors and other coefficients, flown by a
  // controller that believes the hover thrust is 0.30 (the plant's is 0.85 g / 26 = 0.3207).
  const experiment::Scenario s = experiment::parse_scenario(
      "name: lemniscate_plain\n"
      "duration: 30\n"
      "vehicle: {mass: 0.85, motor_max_thrust: 6.5, c_lift: 1.0, c_drag: 0.06}\n"
      "model: {mass: 0.85, c_lift: 1.0, c_drag: 0.06}\n"
      "thrust: {hover: 0.30}\n"
      "trajectory: {type: lemniscate, half_width: 1.5, period: 10, center: [0, 0, 1.5]}\n"
      "fault: {type: none}\n",
      "lemniscate_plain");
  const sim::VehicleParams& plant = s.config.sim.vehicle;
  ASSERT_NEAR(plant.hover_thrust(), 0.3207, 1e-4);
  const IdentifyResult r = identify_flight(s, "lemniscate");
  EXPECT_NEAR(r.hover.value, plant.hover_thrust(), 0.01 * plant.hover_thrust());
  EXPECT_NEAR(r.c_lift.value, plant.aero.c_lift, 0.05 * plant.aero.c_lift);
  EXPECT_NEAR(r.c_drag.value, plant.aero.c_drag, 0.05 * plant.aero.c_drag);
  ASSERT_TRUE(r.configured_hover.has_value());
  EXPECT_DOUBLE_EQ(*r.configured_hover, 0.30);
}

/// The same flight as the controller saw it: the mocap's samples (noise, 120 Hz, latency: measured
/// at their sample tick, arrived when delivered) and the thrust each controller step commanded.
FlightData sensed_flight(const experiment::Scenario& s) {
  const auto trajectory = s.trajectory.make();
  experiment::ClosedLoop loop(s.config, *trajectory);
  loop.reset();
  FlightData d;
  d.source = "sensed";
  d.format = "test";
  std::int64_t last_tick = -1;
  std::size_t rows = 0;
  while (loop.step()) {
    const sim::Simulator& sim = loop.simulator();
    const sim::SensorReadout m = sim.measurement();
    if (m.sample_tick != last_tick) {
      last_tick = m.sample_tick;
      const Scalar sampled = static_cast<Scalar>(m.sample_tick) * sim.dt();
      const Scalar arrived = sampled + m.sample_age_s;
      d.position_W.push(arrived, sampled, m.x_W);
      d.velocity_W.push(arrived, sampled, m.v_W);
      d.euler.push(arrived, sampled, m.euler);
      d.omega_B.push(arrived, sampled, m.omega_B);
    }
    if (loop.log().rows.size() > rows) {
      rows = loop.log().rows.size();
      const record::LogRow& r = loop.log().rows.back();
      d.thrust.push(r.t, r.t, r.throttle);
    }
  }
  d.end_s = loop.last_row_time();
  d.airborne.push_back({0.0, d.end_s, false});
  return d;
}

TEST(IdentifySimulated, InjectedFaultsAreLeftOut) {
  // A 20 % effectiveness loss 10-20 s and a weak motor 22-26 s: the logged thrust is the command
  // before the fault, not what the motors made.
  const experiment::Scenario s = experiment::parse_scenario(
      "name: lemniscate_faults\n"
      "duration: 40\n"
      "vehicle: {mass: 0.85, motor_max_thrust: 6.5, c_lift: 1.0, c_drag: 0.06}\n"
      "model: {mass: 0.85, c_lift: 1.0, c_drag: 0.06}\n"
      "trajectory: {type: lemniscate, half_width: 1.5, period: 10, center: [0, 0, 1.5]}\n"
      "fault: {type: effectiveness, shape: abrupt, magnitude: 0.2, start: 10, end: 20}\n"
      "motor_faults: [{motor: 3, dk: 0.2, start: 22, end: 26}]\n"
      "phases: [[0, 40]]\n",
      "lemniscate_faults");
  const sim::VehicleParams& plant = s.config.sim.vehicle;
  const experiment::RunResult run = experiment::run_scenario(s);
  ASSERT_FALSE(run.summary.crash.has_value());
  const std::string dir =
      (std::filesystem::temp_directory_path() / "identify_test_faults").string();
  experiment::write_run_results(dir, s, run.log, run.summary, false);
  const auto& c = s.config.controller;
  FlightData d =
      load_log_csv(dir + "/log.csv", {c.normalizer.hover_thrust, c.normalizer.min_thrust,
                                      c.normalizer.max_thrust, c.model.mass_kg * c.model.gravity});
  std::filesystem::remove_all(dir);
  ASSERT_EQ(d.injected_fault.size(), 2U);
  IdentifyOptions o;
  o.mass_kg = 0.85;
  const IdentifyResult r = identify(d, o);
  // 14 s of faults at 200 Hz, and 5 tau = 0.125 s after each.
  EXPECT_NEAR(static_cast<double>(r.fault_samples), 14.25 * 200.0, 4.0);
  EXPECT_NEAR(r.hover.value, plant.hover_thrust(), 0.01 * plant.hover_thrust());
  EXPECT_NEAR(r.c_lift.value, plant.aero.c_lift, 0.05 * plant.aero.c_lift);
  EXPECT_NEAR(r.c_drag.value, plant.aero.c_drag, 0.05 * plant.aero.c_drag);
  EXPECT_NE(identification_fragment(r).find("samples during an injected fault left out"),
            std::string::npos);
  // Kept in, the faults spoil the fit: the drag is lost in the residual.
  d.injected_fault.clear();
  const std::string why = message_of(d, o);
  EXPECT_NE(why.find("C_D is not identifiable from this log"), std::string::npos) << why;
}

TEST(IdentifySimulated, CircleFromTheNoisySensorsHasTheDragWithinItsWideInterval) {
  // The paper's circle at 0.5 m/s has a drag of 0.01 N: in the mocap's noise (velocity 0.01 m/s,
  // attitude 0.2 deg) the hover thrust and the lift stay sharp, the drag is known to about 50 %,
  // and its interval says so.
  const experiment::Scenario s =
      experiment::parse_scenario(experiment::embedded_scenario_text("nominal"), "nominal");
  const sim::VehicleParams& plant = s.config.sim.vehicle;
  const IdentifyResult r = identify(sensed_flight(s), IdentifyOptions{});
  EXPECT_NEAR(r.hover.value, plant.hover_thrust(), 0.01 * plant.hover_thrust());
  EXPECT_NEAR(r.c_lift.value, plant.aero.c_lift, 0.05 * plant.aero.c_lift);
  EXPECT_LT(std::abs(r.c_lift.value - plant.aero.c_lift), r.c_lift.ci95);
  EXPECT_LT(std::abs(r.c_drag.value - plant.aero.c_drag), r.c_drag.ci95);
  EXPECT_GT(r.c_drag.ci95, 0.25 * plant.aero.c_drag);
  EXPECT_LT(r.c_drag.ci95, 0.75 * plant.aero.c_drag);
}

TEST(IdentifySimulated, LemniscateFromTheNoisySensorsGivesThePlantsValues) {
  // Faster (to 1.1 m/s) and heavier: the drag is five times larger and found within 5 %.
  const experiment::Scenario s = experiment::parse_scenario(
      "name: lemniscate_sensed\n"
      "duration: 30\n"
      "vehicle: {mass: 0.85, motor_max_thrust: 6.5, c_lift: 1.0, c_drag: 0.06}\n"
      "model: {mass: 0.85, c_lift: 1.0, c_drag: 0.06}\n"
      "trajectory: {type: lemniscate, half_width: 1.5, period: 10, center: [0, 0, 1.5]}\n"
      "fault: {type: none}\n",
      "lemniscate_sensed");
  IdentifyOptions o;
  o.mass_kg = 0.85;
  const IdentifyResult r = identify(sensed_flight(s), o);
  const sim::VehicleParams& plant = s.config.sim.vehicle;
  EXPECT_NEAR(r.hover.value, plant.hover_thrust(), 0.01 * plant.hover_thrust());
  EXPECT_NEAR(r.c_lift.value, plant.aero.c_lift, 0.05 * plant.aero.c_lift);
  EXPECT_NEAR(r.c_drag.value, plant.aero.c_drag, 0.05 * plant.aero.c_drag);
  EXPECT_LT(std::abs(r.hover.value - plant.hover_thrust()), r.hover.ci95);
  EXPECT_LT(std::abs(r.c_lift.value - plant.aero.c_lift), r.c_lift.ci95);
  EXPECT_LT(std::abs(r.c_drag.value - plant.aero.c_drag), r.c_drag.ci95);
}

TEST(IdentifySamples, PX4HopGivesTheHoverThrustAndRefusesLiftAndDrag) {
  // The shipped PX4 SITL flight (examples/logs; the sample log sample_px4_events.ulg unchanged):
  // a vertical hop, PX4's own estimator says 0.49.
  const FlightData d = load_ulog(SUPERTWIST_FLIGHT_LOG);
  IdentifyOptions o;
  const std::string why = message_of(d, o);
  EXPECT_NE(why.find("C_L and C_D are not identifiable from this log: it has no horizontal "
                     "manoeuvre (max horizontal speed 0.03 m/s; 0 s at or above 0.3 m/s"),
            std::string::npos)
      << why;
  o.fit = IdentifyFit::kHoverOnly;
  const IdentifyResult r = identify(d, o);
  EXPECT_NEAR(r.hover.value, 0.489, 0.002);
  EXPECT_LT(r.hover.ci95, 0.01);
  EXPECT_GT(r.hover.ci95, 0.0);
  // Velocity at about 10 Hz in flight: windows of 5 sample intervals.
  EXPECT_NEAR(r.window_s, 0.48, 0.03);
  EXPECT_GE(r.windows, 5U);
}

}  // namespace
}  // namespace supertwist::learn
