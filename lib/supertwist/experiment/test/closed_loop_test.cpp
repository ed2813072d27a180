#include "supertwist/experiment/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/summary.hpp"
#include "supertwist/experiment/table1.hpp"
#include "supertwist/math/rotation.hpp"

namespace supertwist::experiment {
namespace {

ClosedLoopConfig paper_config(Scalar duration_s) {
  ClosedLoopConfig c;  // defaults: paper's controller, default vehicle and sensor noise
  c.duration_s = duration_s;
  return c;
}

ClosedLoopConfig paper_abrupt_additive() {
  ClosedLoopConfig c = paper_config(60.0);
  c.fault.type = fault::FaultType::kAdditive;
  c.fault.profile = fault::Profile::abrupt(1.0, 15.0, 45.0);
  return c;
}

struct ErrorStats {
  Scalar max_e = 0.0, max_exy = 0.0, max_ez = 0.0, rms_e = 0.0;
};

ErrorStats errors_after(const record::FlightLog& log, Scalar t0) {
  ErrorStats s;
  int n = 0;
  for (const record::LogRow& r : log.rows) {
    if (r.t < t0) continue;
    const Scalar e = std::sqrt(r.ex * r.ex + r.ey * r.ey + r.ez * r.ez);
    s.max_e = std::max(s.max_e, e);
    s.max_exy = std::max(s.max_exy, std::hypot(r.ex, r.ey));
    s.max_ez = std::max(s.max_ez, std::abs(r.ez));
    s.rms_e += e * e;
    ++n;
  }
  s.rms_e = std::sqrt(s.rms_e / std::max(n, 1));
  return s;
}

// Finding: with the paper's lambda_omega = 1.0, (14) makes the attitude follow Phi_d with
// a 1 s time constant, slower than the position loop (lambda = 4 1/s plus the super-twisting term,
// whose sig() has infinite gain at 0). In this simulator that leaves a horizontal limit cycle of
// about 10-16 cm amplitude, with or without sensor noise (noise only starts it in hover); the
// altitude channel is unaffected (|e_z| < 6 mm). lambda_omega = 4 removes it (|e| < 1.2 cm), which
// shows it is the attitude gain and not the plant, the inner loop or the sensors.
// These tests pin the finding; the paper's gains are not changed.

ErrorStats fly(const control::Trajectory& traj, Scalar lambda_omega, bool noise, Scalar duration_s,
               const Vec3* start = nullptr) {
  ClosedLoopConfig c = paper_config(duration_s);
  c.controller.controller.lambda_omega = lambda_omega;
  if (!noise) c.sim.sensors = sim::SensorParams::noiseless();
  if (start != nullptr) c.initial.position = *start;
  ClosedLoop loop(c, traj);
  const record::FlightLog log = loop.run();
  EXPECT_FALSE(log.crashed) << log.crash_reason << " at " << log.crash_time_s;
  return errors_after(log, 5.0);
}

void print(const char* name, const ErrorStats& s) {
  std::printf("%s: max|e| %.4f m, max|e_xy| %.4f, max|e_z| %.4f, rms|e| %.4f (t >= 5 s)\n", name,
              s.max_e, s.max_exy, s.max_ez, s.rms_e);
}

TEST(ClosedLoop, HoverWithPaperGainsKeepsAltitudeErrorBelow5cmAfter5s) {
  const control::HoverTrajectory hover({0.0, 0.0, 1.5});
  const Vec3 start(0.0, 0.0, 1.4);  // 10 cm low
  const ErrorStats s = fly(hover, 1.0, true, 30.0, &start);
  print("hover, paper gains, noise", s);
  EXPECT_LT(s.max_ez, 0.05);
  // the horizontal limit cycle of the finding above, started by the sensor noise
  EXPECT_GT(s.max_exy, 0.05);
  EXPECT_LT(s.max_exy, 0.25);
}

TEST(ClosedLoop, PaperCircleWithPaperGainsKeepsAltitudeErrorBelow5cmAfter5s) {
  const control::CircleTrajectory circle;  // x_d = [cos 0.5t, sin 0.5t, 1.5]
  const ErrorStats s = fly(circle, 1.0, true, 60.0);
  print("circle, paper gains, noise", s);
  EXPECT_LT(s.max_ez, 0.05);
  EXPECT_GT(s.max_exy, 0.05);  // finding above; also without noise:
  EXPECT_LT(s.max_exy, 0.25);
  const ErrorStats q = fly(circle, 1.0, false, 60.0);
  print("circle, paper gains, no noise", q);
  EXPECT_GT(q.max_exy, 0.05);
  EXPECT_LT(q.max_exy, 0.25);
}

TEST(ClosedLoop, FasterAttitudeGainKeepsErrorBelow5cmAfter5s) {
  // Diagnostic only (lambda_omega = 4 instead of the paper's 1.0): the simulator itself tracks.
  const control::HoverTrajectory hover({0.0, 0.0, 1.5});
  const control::CircleTrajectory circle;
  const Vec3 start(0.0, 0.0, 1.4);
  const ErrorStats h = fly(hover, 4.0, true, 30.0, &start);
  const ErrorStats c = fly(circle, 4.0, true, 60.0);
  print("hover, lambda_omega 4, noise", h);
  print("circle, lambda_omega 4, noise", c);
  EXPECT_LT(h.max_e, 0.05);
  EXPECT_LT(c.max_e, 0.05);
}

// setpoint: attitude. The same controller's thrust and Phi_d, flown by a PX4-like attitude
// controller (sim::AttitudeController, PX4's default gains) in front of the rate loop instead of
// the body rates omega_d of (14): the paper's four flights track within 5 cm (RMS |e| over 0-15 s),
// as the paper reports, and Table I's bounds of 0-15 s and 15-30 s still hold.
TEST(ClosedLoopSetpoint, AttitudeSetpointsFlyThePapersFlightsWithinFiveCentimetres) {
  std::vector<Scenario> flights;
  for (const Table1Row& row : paper_table1()) {
    flights.push_back(parse_scenario(embedded_scenario_text(row.scenario), row.scenario));
    flights.back().config.setpoint = SetpointInterface::kAttitude;
  }
  const std::vector<RunResult> results = run_scenarios(flights, 0);
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const Table1Row& row = paper_table1()[i];
    const Summary& s = results[i].summary;
    ASSERT_FALSE(s.crashed()) << row.scenario;
    std::printf(
        "%s, attitude setpoints: RMS |e| 0-15 s %.4f m, 15-30 s %.4f m; RMS e_z %.4f, %.4f m\n",
        row.scenario.c_str(), s.phases[0].rms_e, s.phases[1].rms_e, s.phases[0].rms_ez,
        s.phases[1].rms_ez);
    EXPECT_LE(s.phases[0].rms_e, 0.05) << row.scenario;
    EXPECT_LE(s.phases[1].rms_e, 0.05) << row.scenario;
    EXPECT_LT(s.phases[0].rms_ez, 0.02) << row.scenario;          // the reproduction's bound
    EXPECT_LE(s.phases[1].rms_ez, row.paper[1]) << row.scenario;  // Table I, 15-30 s
  }
}

// Rates mode (the default) sends what it always sent: the rate loop's setpoint is the command's
// thrust and omega_d at every controller step, and the attitude loop never runs. Attitude mode
// sends q(Phi_d) with a zero yaw-rate feed-forward (the circle's psi_d is constant).
TEST(ClosedLoopSetpoint, RatesModeSendsBodyRatesAndAttitudeModeTheAttitude) {
  const control::CircleTrajectory circle;
  ClosedLoopConfig c = paper_config(3.0);
  ASSERT_EQ(c.setpoint, SetpointInterface::kRates);
  ClosedLoop rates(c, circle);
  c.setpoint = SetpointInterface::kAttitude;
  ClosedLoop attitude(c, circle);
  const int per_step = c.sim.rates.physics_hz / c.sim.rates.controller_hz;
  for (int k = 0; k < 3000; ++k) {
    const bool ctrl_tick = k % per_step == 0;
    rates.step();
    attitude.step();
    if (!ctrl_tick) continue;
    ASSERT_EQ(rates.simulator().setpoint_mode(), sim::SetpointMode::kRates);
    EXPECT_EQ(rates.simulator().setpoint().omega_B, rates.controller().command().omega_d_B) << k;
    EXPECT_EQ(rates.simulator().setpoint().thrust, rates.log().rows.back().throttle) << k;
    ASSERT_EQ(attitude.simulator().setpoint_mode(), sim::SetpointMode::kAttitude);
    const sim::AttitudeSetpoint& sp = attitude.simulator().attitude_setpoint();
    const Quat q_d = math::quaternion_from_euler(attitude.controller().command().euler_d);
    EXPECT_LT(sp.q_WB_d.angularDistance(q_d), 1e-12) << k;
    EXPECT_EQ(sp.yaw_rate_ff, 0.0);
    EXPECT_EQ(sp.thrust, attitude.log().rows.back().throttle) << k;
  }
  // The two interfaces fly differently (the same seed and sensor noise).
  EXPECT_NE(rates.simulator().state(), attitude.simulator().state());
  // Attitude mode allocates nothing either.
  const supertwist::test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) attitude.step();
  EXPECT_EQ(counter.count(), 0u);
}

// State-age compensation in process: with the mocap 110 ms late (what `fly` meets through a
// 100 ms link), the compensated fault's altitude error is over three times the 10 ms flight's;
// carrying each sample forward over its age (predict) takes most of it back. predict off is the
// loop as it was, bit for bit (the default).
TEST(ClosedLoopPredict, CarryingTheSampleOverItsAgeTakesBackMostOfWhatLatencyCosts) {
  const std::string path = std::string(SUPERTWIST_SOURCE_DIR) + "/examples/fly_short.yaml";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  auto fly = [&](Scalar latency, bool predict) {
    Scenario sc = parse_scenario(text.str(), path);
    sc.config.sim.sensors.mocap.latency_s = latency;
    sc.config.predict = predict;
    return run_scenarios({sc}, 0)[0].summary.phases[1].rms_ez;  // 5-12 s: fault on, compensated
  };
  const Scalar base = fly(0.01, false), late = fly(0.11, false), late_predicted = fly(0.11, true);
  const Scalar predicted = fly(0.01, true);
  std::printf("RMS e_z 5-12 s: 10 ms %.4f m (predicted %.4f m), 110 ms %.4f m (predicted %.4f m)\n",
              base, predicted, late, late_predicted);
  EXPECT_GT(late, 3.0 * base);
  EXPECT_LT(late_predicted, 1.7 * base);
  EXPECT_LT(late_predicted, 0.5 * late);
  EXPECT_LT(predicted, 1.05 * base);
}

TEST(ClosedLoopWind, SteadyWindGivesTheAnalyticDragOffset) {
  // Hovering in a steady 2 m/s wind along +x (no noise, the horizontal lift law, lambda_omega 4
  // against the paper gains' horizontal limit cycle): the air-relative velocity is [-2, 0, 0], so
  // the plant feels drag D = C_D W^2 downwind and lift L = C_L W^2 down. Holding position, the
  // thrust T = sqrt(D^2 + (M g + L)^2) leans into the wind by atan(D / (M g + L)). The observer's
  // model sees ground velocity zero, hence no aerodynamic force, and (7) in steady state gives
  // f_hat = f_th - M g cos(tilt) = T - M g (M g + L) / T. C_L 0.1, not the paper's 1.2: its
  // 4.8 N of lift at 2 m/s, arriving at once, brings the vehicle down before the observer has it.
  ClosedLoopConfig c = paper_config(30.0);
  c.sim.sensors = sim::SensorParams::noiseless();
  c.sim.vehicle.lift = sim::LiftLaw::kHorizontal;
  c.sim.vehicle.aero.c_lift = 0.1;
  c.controller.model.aero.c_lift = 0.1;
  c.sim.wind.mean_mps = {2.0, 0.0, 0.0};
  c.controller.controller.lambda_omega = 4.0;
  const control::HoverTrajectory hover({0.0, 0.0, 1.5});
  ClosedLoop loop(c, hover);
  const record::FlightLog log = loop.run();
  ASSERT_FALSE(log.crashed) << log.crash_reason;
  const sim::VehicleParams& v = c.sim.vehicle;
  const Scalar W2 = 4.0, D = v.aero.c_drag * W2, L = v.aero.c_lift * W2;
  const Scalar Mg = v.mass_kg * v.gravity, T = std::hypot(D, Mg + L);
  Scalar theta = 0.0, phi = 0.0, f_hat = 0.0, f_th = 0.0, e = 0.0;
  int n = 0;
  for (const record::LogRow& r : log.rows) {
    if (r.t < 20.0) continue;
    theta += r.theta;
    phi += r.phi;
    f_hat += r.f_loss_hat;
    f_th += r.f_th;
    e = std::max(e, std::sqrt(r.ex * r.ex + r.ey * r.ey + r.ez * r.ez));
    ++n;
  }
  theta /= n, phi /= n, f_hat /= n, f_th /= n;
  std::printf(
      "steady 2 m/s wind: roll %.5f, pitch %.5f rad (analytic %.5f), f_th %.4f N (%.4f), f_hat "
      "%.4f N "
      "(%.4f), max |e| %.4f m\n",
      phi, theta, -std::atan2(D, Mg + L), f_th, T, f_hat, T - Mg * (Mg + L) / T, e);
  // Leaning into the wind (body z towards -x), within 2 %: the vehicle is not quite still (the
  // attitude loop's millimetre oscillation), and the mean of T sin(theta) is not T sin(mean).
  EXPECT_NEAR(theta, -std::atan2(D, Mg + L), 0.02 * std::atan2(D, Mg + L));
  // No lean across the wind: the mean roll over that oscillation is -4e-5, 4e-5 or 2e-4 rad as the
  // motor commands round (perturbing them by 1e-15 moves it between those), so it is bounded by
  // 3 % of the lean into the wind.
  EXPECT_NEAR(phi, 0.0, 0.03 * std::atan2(D, Mg + L));
  EXPECT_NEAR(f_th, T, 2e-3);
  EXPECT_NEAR(f_hat, T - Mg * (Mg + L) / T, 2e-3);
  EXPECT_LT(e, 0.01);
}

TEST(ClosedLoop, LogHasOneRowPerControllerStepWithTheDesignColumns) {
  const control::CircleTrajectory circle;
  ClosedLoop loop(paper_abrupt_additive(), circle);
  const record::FlightLog log = loop.run();
  ASSERT_FALSE(log.crashed);
  ASSERT_EQ(log.rows.size(), 12000u);  // 60 s at 200 Hz
  EXPECT_DOUBLE_EQ(log.rows[1].t, 0.005);
  EXPECT_NEAR(log.rows.back().t, 59.995, 1e-9);
  ASSERT_EQ(record::LogRow::column_names().size(), 34u);
  EXPECT_EQ(record::LogRow::column_names().front(), "t");
  EXPECT_EQ(record::LogRow::column_names()[3], "z");
  EXPECT_EQ(record::LogRow::column_names()[21], "f_loss");
  EXPECT_EQ(record::LogRow::column_names().back(), "alarm");
  const record::LogRow& r = log.rows[4000];  // t = 20 s: fault on, compensation on
  EXPECT_EQ(r.value(3), r.z);
  EXPECT_EQ(r.value(21), r.f_loss);
  EXPECT_EQ(r.value(32), r.comp_active);
  EXPECT_DOUBLE_EQ(r.t, 20.0);
  EXPECT_DOUBLE_EQ(r.f_loss, 0.8);  // M * 1.0 m/s^2
  EXPECT_EQ(r.fault_active, 1.0);
  EXPECT_EQ(r.comp_active, 1.0);
  EXPECT_NEAR(r.ex, r.x - r.xd, 1e-15);
  // throttle = normalize(f_th - f_loss) with the controller's normaliser
  EXPECT_NEAR(r.throttle, (r.f_th - r.f_loss) * 0.80 * kGravity / 28.0 / (0.80 * kGravity), 1e-12);
  const record::LogRow& late = log.rows[8000];  // 40 s: fault on, compensation off
  EXPECT_EQ(late.fault_active, 1.0);
  EXPECT_EQ(late.comp_active, 0.0);
  EXPECT_EQ(log.rows[10000].fault_active, 0.0);  // 50 s
  EXPECT_EQ(log.rows[10000].f_loss, 0.0);
  // the observer estimates the loss: mean f_loss_hat over 20-30 s near 0.8 N
  Scalar mean_hat = 0.0;
  for (int k = 4000; k < 6000; ++k) mean_hat += log.rows[k].f_loss_hat;
  mean_hat /= 2000.0;
  std::printf("mean f_loss_hat over 20-30 s: %.3f N (true 0.8 N)\n", mean_hat);
  EXPECT_NEAR(mean_hat, 0.8, 0.2);
}

TEST(ClosedLoop, NoNonFiniteValueEverAppearsInTheLog) {
  const control::CircleTrajectory circle;
  for (fault::FaultType type : {fault::FaultType::kAdditive, fault::FaultType::kEffectiveness}) {
    ClosedLoopConfig c = paper_abrupt_additive();
    c.fault.type = type;
    if (type == fault::FaultType::kEffectiveness) c.fault.profile.magnitude = 0.10;
    ClosedLoop loop(c, circle);
    const record::FlightLog log = loop.run();
    ASSERT_FALSE(log.crashed);
    for (const record::LogRow& r : log.rows) {
      for (std::size_t i = 0; i < record::LogRow::kColumnCount; ++i) {
        ASSERT_TRUE(std::isfinite(r.value(i)))
            << record::LogRow::column_names()[i] << " at t = " << r.t;
      }
    }
  }
}

TEST(ClosedLoop, SameSeedGivesByteIdenticalHistoriesAndAnotherSeedDiffers) {
  const control::CircleTrajectory circle;
  ClosedLoopConfig c = paper_abrupt_additive();
  c.duration_s = 20.0;
  const record::FlightLog a = ClosedLoop(c, circle).run();
  const record::FlightLog b = ClosedLoop(c, circle).run();
  ClosedLoop reused(c, circle);
  reused.run();
  const record::FlightLog b2 = reused.run();  // a reset() really restarts the run
  c.seed = 2;
  const record::FlightLog d = ClosedLoop(c, circle).run();
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_EQ(a.rows.size(), b2.rows.size());
  ASSERT_EQ(a.rows.size(), d.rows.size());
  const std::size_t bytes = a.rows.size() * sizeof(record::LogRow);
  EXPECT_EQ(std::memcmp(a.rows.data(), b.rows.data(), bytes), 0);
  EXPECT_EQ(std::memcmp(a.rows.data(), b2.rows.data(), bytes), 0);
  EXPECT_NE(std::memcmp(a.rows.data(), d.rows.data(), bytes), 0);
}

TEST(ClosedLoop, FullTickAllocatesNothing) {
  const control::CircleTrajectory circle;
  ClosedLoopConfig c = paper_abrupt_additive();
  c.motor_faults.dk[0] = fault::Profile::abrupt(0.1, 0.5, 2.0);
  ClosedLoop loop(c, circle);
  loop.step();
  const supertwist::test::AllocationCounter counter;
  for (int k = 0; k < 3000; ++k) loop.step();  // 3 s: controller, mocap, faults and logging
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(loop.log().rows.size(), 601u);
}

// The streaming path, as `run` flies: every step to the metrics, the logged rows to a sink. Across
// the fault's onset (1 s) and the motor fault's window, nothing is allocated either.
TEST(ClosedLoop, FullTickWithStreamedLogAndMetricsAllocatesNothing) {
  Scenario s = parse_scenario(
      "duration: 4\nfault: {type: additive, start: 1, end: 3}\nlog: {decimation: 2}\n"
      "motor_faults: [{motor: 1, dk: 0.1, start: 0.5, end: 2}]\n",
      "stream.yaml");
  const std::unique_ptr<control::Trajectory> traj = s.trajectory.make();
  ClosedLoop loop(s.config, *traj);
  SummaryBuilder metrics(s);
  struct CountRows final : record::LogSink {
    std::size_t n = 0;
    void on_row(const record::LogRow&) noexcept override { ++n; }
  } log;
  loop.set_step_sink(&metrics);
  loop.set_log_sink(&log);
  loop.reset();
  loop.step();
  const supertwist::test::AllocationCounter counter;
  while (loop.step()) {
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(loop.log().rows.empty());
  EXPECT_EQ(log.n, 400u);  // 800 controller steps, every 2nd logged
  const Summary sum = metrics.finish(loop.log(), log.n);
  EXPECT_EQ(sum.steps, 800u);
  EXPECT_EQ(sum.observer.windows.size(), 2u);
}

// Wind, turbulence and a gust (the turbulence stepped every physics tick): nothing allocated, every
// logged value finite, the same bytes from the same seed.
TEST(ClosedLoopWind, WindyFlightAllocatesNothingStaysFiniteAndRepeats) {
  const Scenario s = parse_scenario(
      "duration: 6\nvehicle: {lift: horizontal, c_lift: 0.01}\n"
      "wind: {mean: [3, 1, 0], turbulence: severe, gust: {amplitude: 4, start: 2, length: 1}}\n",
      "windy.yaml");
  const std::unique_ptr<control::Trajectory> traj = s.trajectory.make();
  ClosedLoop loop(s.config, *traj);
  loop.step();
  {
    const supertwist::test::AllocationCounter counter;
    while (loop.step()) {
    }
    EXPECT_EQ(counter.count(), 0u);
  }
  const record::FlightLog a = loop.log();
  ASSERT_FALSE(a.crashed) << a.crash_reason;
  for (const record::LogRow& r : a.rows) {
    for (std::size_t i = 0; i < record::LogRow::kColumnCount; ++i)
      ASSERT_TRUE(std::isfinite(r.value(i))) << record::LogRow::column_names()[i] << " at " << r.t;
  }
  const record::FlightLog b = loop.run();
  ASSERT_EQ(a.rows.size(), b.rows.size());
  EXPECT_EQ(std::memcmp(a.rows.data(), b.rows.data(), a.rows.size() * sizeof(record::LogRow)), 0);
}

// Both observer designs through the whole closed loop (default sensor noise): a 2 m/s^2 abrupt
// additive loss in a hover at 4 s, compensation on. The adaptive design catches it in a fraction
// of the paper's time, the vehicle drops a fraction as far, and the flight stays deterministic,
// finite and allocation-free.
TEST(ClosedLoop, AdaptiveObserverCatchesALargeLossFasterAndHoldsAltitude) {
  Scenario s = parse_scenario(
      "duration: 12\ntrajectory: {type: hover}\n"
      "fault: {type: additive, shape: abrupt, magnitude: 2.0, start: 4, end: 12}\n"
      "compensation: {on: 0, off: never}\nphases: [[0, 4], [4, 9], [9, 12]]\n",
      "hover.yaml");
  const auto fly = [&](control::ObserverDesign d, Scalar& caught, Scalar& max_ez) {
    s.config.controller.observer.design = d;
    const auto traj = s.trajectory.make();
    ClosedLoop loop(s.config, *traj);
    const record::FlightLog log = loop.run();
    EXPECT_FALSE(log.crashed);
    caught = -1.0;  // first time after which |f_loss - f̂| stays below 10 % of 1.6 N (to 9 s)
    max_ez = 0.0;
    for (const record::LogRow& r : log.rows) {
      if (r.t < 4.0 || r.t >= 9.0) continue;
      max_ez = std::max(max_ez, std::abs(r.ez));
      if (std::abs(r.f_loss - r.f_loss_hat) > 0.16)
        caught = -1.0;
      else if (caught < 0.0)
        caught = r.t - 4.0;
      for (std::size_t i = 0; i < record::LogRow::kColumnCount; ++i)
        EXPECT_TRUE(std::isfinite(r.value(i))) << record::LogRow::column_names()[i];
    }
    return log;
  };
  Scalar paper_caught = 0, paper_ez = 0, adapt_caught = 0, adapt_ez = 0;
  fly(control::ObserverDesign::kPaper, paper_caught, paper_ez);
  const record::FlightLog a = fly(control::ObserverDesign::kAdaptive, adapt_caught, adapt_ez);
  std::printf("2 N hover loss: caught after %.2f s (paper %.2f s), max |e_z| %.3f m (paper %.3f)\n",
              adapt_caught, paper_caught, adapt_ez, paper_ez);
  ASSERT_GE(adapt_caught, 0.0);
  EXPECT_LT(adapt_caught, 0.5);
  EXPECT_TRUE(paper_caught < 0.0 || paper_caught > 1.5);
  EXPECT_LT(adapt_ez, 0.10);
  EXPECT_LT(adapt_ez, 0.5 * paper_ez);
  Scalar c2 = 0, e2 = 0;
  const record::FlightLog b = fly(control::ObserverDesign::kAdaptive, c2, e2);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  EXPECT_EQ(std::memcmp(a.rows.data(), b.rows.data(), a.rows.size() * sizeof(record::LogRow)), 0);

  const auto traj = s.trajectory.make();
  ClosedLoop loop(s.config, *traj);  // adaptive
  loop.step();
  const supertwist::test::AllocationCounter counter;
  for (int k = 0; k < 6000; ++k) loop.step();  // across the onset at 4 s
  EXPECT_EQ(counter.count(), 0u);
}

// The ground. A vehicle that starts on it rests until its thrust lifts it and flies the mission
// (overshooting by half a metre: the STC's altitude integrator winds up while it waits);
// a loss that creeps up to 85 % brings a hovering vehicle down: with the horizontal lift law it
// touches down at 0.69 m/s and lands (the run ends there, status landed); with the paper's law,

/// Hover at 1.5 m while the motors' effectiveness creeps from 0 to 85 % lost over 40 s, under the
/// lift law `lift`, with `extra` YAML: the log and the summary.
std::pair<record::FlightLog, Summary> fly_creeping_loss(const std::string& lift,
                                                        const std::string& extra) {
  const Scenario creep = parse_scenario(
      "duration: 60\nvehicle: {lift: " + lift +
          "}\ntrajectory: {type: hover, position: [0, 0, 1.5]}\n"
          "fault: {type: effectiveness, shape: gradual, magnitude: 0.85, start: 0, end: 60, "
          "ramp: 40}\ncompensation: {off: never}\nphases: [[0, 60]]\n" +
          extra,
      "creep.yaml");
  const auto traj = creep.trajectory.make();
  ClosedLoop loop(creep.config, *traj);
  SummaryBuilder metrics(creep);
  loop.set_step_sink(&metrics);
  record::FlightLog log = loop.run();
  Summary sum = metrics.finish(log, log.rows.size());
  return {std::move(log), std::move(sum)};
}

// whose lift grows with the sink rate, at 1.02 m/s, more than a landing allows: a crash.
TEST(ClosedLoopGround, AGroundStartTakesOffAndACreepingLossLandsOrCrashes) {
  Scenario up = parse_scenario(
      "duration: 30\ntrajectory: {type: hover, position: [0, 0, 1.5]}\n"
      "initial: {position: [0, 0, 0]}\nfault: {type: none}\n",
      "takeoff.yaml");
  {
    const auto traj = up.trajectory.make();
    ClosedLoop loop(up.config, *traj);
    EXPECT_TRUE(loop.simulator().on_ground());
    const record::FlightLog log = loop.run();
    EXPECT_FALSE(log.crashed);
    EXPECT_FALSE(log.landed);
    EXPECT_NEAR(log.rows.back().z, 1.5, 0.05);
    EXPECT_EQ(log.rows.front().z, 0.0);
  }
  for (const char* lift : {"horizontal", "paper"}) {
    const auto [log, sum] = fly_creeping_loss(lift, "failsafe: {enabled: false}\n");
    std::printf("creeping loss, lift %s: %s at %.2f s, touchdown %.2f m/s\n", lift,
                to_string(sum.status), log.touchdown_time_s, log.touchdown_speed_mps);
    EXPECT_GT(log.touchdown_time_s, 20.0);
    EXPECT_LT(log.touchdown_time_s, 40.0);
    EXPECT_NEAR(log.rows.back().t, log.touchdown_time_s, 1e-9);  // the last row is the touchdown
    if (std::string(lift) == "horizontal") {
      EXPECT_EQ(sum.status, FlightStatus::kLanded);
      ASSERT_TRUE(sum.landing.has_value());
      EXPECT_LT(sum.landing->speed_mps, 1.0);
      EXPECT_FALSE(sum.crash.has_value());
      EXPECT_NE(summary_json(sum, false).find("\"landing\": {"), std::string::npos);
    } else {
      EXPECT_EQ(sum.status, FlightStatus::kCrashed);
      ASSERT_TRUE(sum.crash.has_value());
      EXPECT_EQ(sum.crash->reason, "hit the ground");
      ASSERT_TRUE(sum.crash->impact_speed_mps.has_value());
      EXPECT_GT(*sum.crash->impact_speed_mps, 1.0);
      EXPECT_FALSE(sum.landing.has_value());
    }
  }
}

// The same creeping loss with the thrust-margin failsafe on (the default): it triggers while the
// margin is still there and the vehicle lands under either lift law, the loss still growing.
TEST(ClosedLoopFailsafe, ACreepingLossTriggersTheFailsafeAndTheVehicleLandsUnderEitherLiftLaw) {
  for (const char* lift : {"horizontal", "paper"}) {
    for (const char* design : {"paper", "adaptive"}) {
      const auto [log, sum] =
          fly_creeping_loss(lift, std::string("observer: {design: ") + design + "}\n");
      std::printf(
          "creeping loss with the failsafe, lift %s, %s observer: %s, failsafe at %.2f s (%s), "
          "touchdown at %.2f s, %.2f m/s\n",
          lift, design, to_string(sum.status), log.failsafe_time_s, log.failsafe_reason,
          log.touchdown_time_s, log.touchdown_speed_mps);
      EXPECT_EQ(sum.status, FlightStatus::kLanded) << lift << " " << design;
      ASSERT_TRUE(sum.failsafe.has_value());
      ASSERT_TRUE(sum.failsafe->triggered_s.has_value());
      EXPECT_EQ(sum.failsafe->reason, "thrust_margin");
      EXPECT_GT(*sum.failsafe->triggered_s, 10.0);  // not before the margin is gone
      EXPECT_LT(*sum.failsafe->triggered_s, log.touchdown_time_s);
      ASSERT_TRUE(sum.failsafe->touchdown_speed_mps.has_value());
      EXPECT_LT(*sum.failsafe->touchdown_speed_mps, 1.0);
      // The descent's reference: x, y held, z_d going down at the landing speed.
      const record::LogRow& last = log.rows.back();
      EXPECT_LT(last.zd, 0.5);
      EXPECT_EQ(last.comp_active, 1.0);
      const std::string json = summary_json(sum, false);
      EXPECT_NE(json.find("\"failsafe\": {\n    \"enabled\": true,\n    \"triggered_s\": "),
                std::string::npos)
          << json;
    }
  }
}

// A battery that sags: the loss it implies grows as the charge goes, the observer follows it (no
// fault is scheduled), PX4's compensation takes part of it back, and the summary reports the pack.
TEST(ClosedLoopBattery, TheObserverFollowsTheSagAndCompensationTakesPartOfItBack) {
  Scalar last_hat[2] = {0.0, 0.0};
  for (const bool comp : {false, true}) {
    const Scenario s = parse_scenario(
        std::string("duration: 40\ntrajectory: {type: hover, position: [0, 0, 1.5]}\n"
                    "fault: {type: none}\nphases: [[0, 40]]\n"
                    "battery: {enabled: true, capacity: 150, initial_charge: 0.9, "
                    "px4_compensation: ") +
            (comp ? "true" : "false") + "}\n",
        "battery.yaml");
    const RunResult r = run_scenario(s);
    ASSERT_FALSE(r.summary.crashed());
    ASSERT_TRUE(r.summary.battery.has_value());
    const BatteryReport& b = *r.summary.battery;
    EXPECT_LT(b.charge_end, 0.3);  // 150 mAh at about 9.5 A: 90 % to under 30 % in 40 s
    EXPECT_NEAR(b.used_mAh, (0.9 - b.charge_end) * 150.0, 1e-6);
    EXPECT_LT(b.thrust_ratio_end, 0.85);
    EXPECT_EQ(b.px4_scale_end > 1.0, comp);
    // The estimate at the end: what the sag takes, f_th (1 - ratio) without compensation.
    const record::LogRow& end = r.log.rows.back();
    last_hat[comp ? 1 : 0] = end.f_loss_hat;
    if (!comp) {
      EXPECT_NEAR(end.f_loss_hat, end.f_th * (1.0 - b.thrust_ratio_end), 0.15);
    }
    EXPECT_NE(summary_json(r.summary, false).find("\"battery\": {"), std::string::npos);
  }
  EXPECT_LT(last_hat[1], 0.8 * last_hat[0]);
}

TEST(ClosedLoop, CrashIsTheCentreBelowTheGroundAndTheLogEndsThere) {
  const control::HoverTrajectory hover({0.0, 0.0, 1.5});
  ClosedLoopConfig c = paper_config(20.0);
  c.fault.type = fault::FaultType::kAdditive;
  c.fault.profile =
      fault::Profile::abrupt(30.0, 1.0, 20.0);  // loses more than the vehicle can lift
  ClosedLoop loop(c, hover);
  const record::FlightLog log = loop.run();
  ASSERT_TRUE(log.crashed);
  EXPECT_STREQ(log.crash_reason, "hit the ground");
  // At min thrust (0.02 of 28 N) the vehicle falls the 1.5 m to the ground (z = 0), faster than g
  // because the paper's lift term C_L |v|^2 is subtracted: 0.55 s at most after the fault at 1 s.
  EXPECT_GT(log.crash_time_s, 1.2);
  EXPECT_LT(log.crash_time_s, 1.6);
  // The last row is at the crash instant, just below the ground (less than one physics tick of
  // falling), falling.
  ASSERT_FALSE(log.rows.empty());
  EXPECT_EQ(log.rows.back().t, log.crash_time_s);
  EXPECT_LT(log.rows.back().z, 0.0);
  EXPECT_GT(log.rows.back().z, 1.05 * log.crash_vz_mps / c.sim.rates.physics_hz);
  EXPECT_EQ(log.crash_z_m, log.rows.back().z);
  EXPECT_EQ(log.crash_vz_mps, log.rows.back().vz);
  EXPECT_LT(log.crash_vz_mps, -2.0);
  // Every row before it was above the ground.
  for (std::size_t i = 0; i + 1 < log.rows.size(); ++i)
    EXPECT_GE(log.rows[i].z, 0.0) << log.rows[i].t;
  EXPECT_LT(log.rows.size(), 400u);
}

TEST(ClosedLoop, PerMotorFaultLogsTheBodyZForceDeficit) {
  const control::HoverTrajectory hover({0.0, 0.0, 1.5});
  ClosedLoopConfig c = paper_config(10.0);
  c.motor_faults.dk[0] = fault::Profile::abrupt(0.2, 3.0, 10.0);
  ClosedLoop loop(c, hover);
  while (loop.step()) {
    if (loop.simulator().time() > 6.0) break;
  }
  ASSERT_FALSE(loop.log().crashed);
  const record::LogRow& r = loop.log().rows.back();
  EXPECT_EQ(r.fault_active, 1.0);
  // deficit = 0.2 F_1 with F_1 near a quarter of the weight (motor 1 works harder to hold attitude)
  EXPECT_GT(r.f_loss, 0.2 * 0.8 * kGravity / 4.0 * 0.9);
  EXPECT_LT(r.f_loss, 0.2 * 0.8 * kGravity / 4.0 * 1.6);
  EXPECT_NEAR(r.f_loss, loop.last_f_loss(), 1e-12);
}

TEST(ClosedLoop, InvalidConfigThrowsNamingTheField) {
  const control::HoverTrajectory hover({0.0, 0.0, 1.5});
  ClosedLoopConfig c;
  c.log_decimation = 0;
  try {
    ClosedLoop loop(c, hover);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("log.decimation"), std::string::npos);
  }
  ClosedLoopConfig d;
  d.sim.vehicle.mass_kg = 0.0;
  EXPECT_THROW(ClosedLoop(d, hover), std::invalid_argument);
}

}  // namespace
}  // namespace supertwist::experiment
