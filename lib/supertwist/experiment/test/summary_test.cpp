#include "supertwist/experiment/summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "supertwist/experiment/runner.hpp"

namespace supertwist::experiment {
namespace {

// A synthetic 60 s log at 200 Hz: e_z = 0.01 in 0-15 s, 0.02 in 15-30, 0.1 in 30-45, 0 after;
// e_x = 0.03 everywhere. An abrupt 0.8 N fault in 15-45 s whose estimate approaches it as
// f̂ = 0.8 (1 - exp(-(t - 15) / 0.2)), so the error e_f = 0.8 exp(-(t-15)/0.2).
Scenario synthetic_scenario() {
  Scenario s = parse_scenario("fault: {type: additive, magnitude: 1.0}\n", "synthetic.yaml");
  return s;
}

record::FlightLog synthetic_log() {
  record::FlightLog log;
  for (int k = 0; k < 12000; ++k) {
    record::LogRow r;
    r.t = k * 0.005;
    r.ez = r.t < 15 ? 0.01 : r.t < 30 ? 0.02 : r.t < 45 ? (k % 2 ? 0.1 : -0.1) : 0.0;
    r.ex = 0.03;
    if (r.t >= 15 && r.t < 45) {
      r.f_loss = 0.8;
      r.f_loss_hat = 0.8 * (1.0 - std::exp(-(r.t - 15.0) / 0.2));
    }
    log.rows.push_back(r);
  }
  return log;
}

TEST(Summary, PhaseMetricsAreExactOnASyntheticLog) {
  const Summary s = summarize(synthetic_scenario(), synthetic_log());
  ASSERT_EQ(s.phases.size(), 4u);
  EXPECT_NEAR(s.phases[0].rms_ez, 0.01, 1e-12);
  EXPECT_NEAR(s.phases[1].rms_ez, 0.02, 1e-12);
  EXPECT_NEAR(s.phases[2].rms_ez, 0.1, 1e-12);
  EXPECT_NEAR(s.phases[2].max_abs_ez, 0.1, 1e-15);
  EXPECT_NEAR(s.phases[3].rms_ez, 0.0, 1e-12);
  EXPECT_NEAR(s.phases[0].rms_e, std::hypot(0.03, 0.01), 1e-12);
  EXPECT_EQ(s.phases[0].samples, 3000u);
}

TEST(Summary, ConvergenceIsWhenTheQuarterSecondMeanStaysWithinFivePercent) {
  const Summary s = summarize(synthetic_scenario(), synthetic_log());
  ASSERT_EQ(s.observer.windows.size(), 1u);
  const FaultWindowMetrics& w = s.observer.windows[0];
  EXPECT_NEAR(w.size_N, 0.8, 1e-12);
  // 0.8 N over the default 0.1 s ramp is 8 N/s, faster than beta = 0.825 N/s: abrupt.
  EXPECT_EQ(w.onset_kind, OnsetKind::kAbrupt);
  EXPECT_DOUBLE_EQ(w.horizon, 30.0);  // the compensation switch
  // The 0.25 s trailing mean of 0.8 exp(-tau/0.2) over [tau-0.25, tau] equals
  // 0.8 * 0.2/0.25 * exp(-tau/0.2) (e^{0.25/0.2} - 1); it falls below 0.04 N at
  // tau = 0.2 ln(0.8 * 0.8 * (e^1.25 - 1) / 0.04) = 0.8757 s (to the 5 ms grid: 0.880 s).
  const double tau = 0.2 * std::log(0.8 * 0.8 * (std::exp(1.25) - 1.0) / 0.04);
  ASSERT_TRUE(s.observer.convergence_time.has_value());
  EXPECT_NEAR(*s.observer.convergence_time, tau, 0.006);
  EXPECT_EQ(s.observer.converged, std::optional<bool>(true));
  // Error after convergence: RMS of 0.8 exp(-tau/0.2) from 0.88 s to the end of the window, over
  // the samples up to the start of the abrupt removal (44.9 s).
  ASSERT_TRUE(s.observer.rms_error_N.has_value());
  EXPECT_GT(*s.observer.rms_error_N, 0.0);
  EXPECT_LT(*s.observer.rms_error_N, 0.003);
  EXPECT_NEAR(w.rms_end, 44.9, 1e-12);
  const nlohmann::json j = nlohmann::json::parse(summary_json(s, false));
  EXPECT_EQ(j["observer"]["faults"][0]["onset"], "abrupt");
  EXPECT_EQ(j["observer"]["faults"][0]["start"], 15.0);
  EXPECT_EQ(j["observer"]["faults"][0]["horizon"], 30.0);
  EXPECT_EQ(j["observer"]["converged"], true);
}

TEST(Summary, NoFaultMeansNullObserverFiguresInJson) {
  const Scenario s = parse_scenario("{}", "none.yaml");
  const nlohmann::json j =
      nlohmann::json::parse(summary_json(summarize(s, synthetic_log()), false));
  EXPECT_TRUE(j["observer"]["rms_error"].is_null());
  EXPECT_TRUE(j["observer"]["convergence_time"].is_null());
  EXPECT_TRUE(j["observer"]["converged"].is_null());
  EXPECT_TRUE(j["crash"].is_null());
  EXPECT_EQ(j["crashed"], false);
  EXPECT_FALSE(j.contains("timing"));
  EXPECT_EQ(j["phases"].size(), 4u);
  for (const char* key : {"t0", "t1", "rms_ez", "rms_e", "max_abs_ez"})
    EXPECT_TRUE(j["phases"][0].contains(key));
}

TEST(Summary, EstimateThatNeverSettlesHasNoConvergenceTime) {
  record::FlightLog log = synthetic_log();
  for (record::LogRow& r : log.rows) {
    if (r.t > 20 && r.t < 29)
      r.f_loss_hat = 0.5;  // wrong for a long time before the horizon (30 s)
    if (r.t >= 29 && r.t < 30) r.f_loss_hat = 0.0;
  }
  const Summary s = summarize(synthetic_scenario(), log);
  // Settles again only after 30 s, the compensation switch, which ends the horizon.
  EXPECT_EQ(s.observer.converged, std::optional<bool>(false));
  EXPECT_FALSE(s.observer.windows[0].convergence_time.has_value());
  EXPECT_FALSE(s.observer.windows[0].rms_error_N.has_value());
  EXPECT_TRUE(s.observer.rms_error_window_N.has_value());  // the whole window's error stays defined
  const nlohmann::json j = nlohmann::json::parse(summary_json(s));
  EXPECT_TRUE(j["observer"]["convergence_time"].is_null());
  EXPECT_TRUE(j["observer"]["rms_error"].is_null());
  EXPECT_TRUE(j["observer"]["faults"][0]["convergence_time"].is_null());
  EXPECT_TRUE(j["observer"]["faults"][0]["rms_error"].is_null());
  EXPECT_TRUE(j["observer"]["rms_error_whole_window"].is_number());
  EXPECT_EQ(j["observer"]["converged"], false);
  EXPECT_TRUE(j["timing"].contains("wall_time_s"));
}

TEST(Summary, ABandHeldForLessThanTwoSecondsBeforeTheHorizonIsNotConvergence) {
  // Wrong until 28.5 s, right from there: the band holds for 1.5 s before the compensation switch
  // at 30 s, less than kMinHold = 2 s.
  record::FlightLog log = synthetic_log();
  for (record::LogRow& r : log.rows) {
    if (r.t >= 15 && r.t < 28.5) r.f_loss_hat = 0.5;
  }
  Summary s = summarize(synthetic_scenario(), log);
  EXPECT_FALSE(s.observer.windows[0].convergence_time.has_value());
  EXPECT_EQ(s.observer.converged, std::optional<bool>(false));
}

TEST(Summary, ABandHeldShorterThanItTookToEnterIsNotConvergence) {
  // Right from 22 s: the 0.25 s mean is back in the band at 22 + 43 x 5 ms = 22.215 s (at most 6
  // of its 50 samples carry the 0.3 N error: 6 x 0.3 / 50 = 0.036 <= 0.04 N), 7.215 s after the
  // onset, and held 7.785 s up to the switch at 30 s: long enough.
  record::FlightLog log = synthetic_log();
  for (record::LogRow& r : log.rows) {
    if (r.t >= 15 && r.t < 22.0) r.f_loss_hat = 0.5;
  }
  Summary s = summarize(synthetic_scenario(), log);
  ASSERT_TRUE(s.observer.windows[0].convergence_time.has_value());
  EXPECT_NEAR(*s.observer.windows[0].convergence_time, 22.215 - 15.0, 1e-9);
  // Right from 23 s: entered 8.215 s after the onset but held only 6.785 s: a band that holds for
  // less time than it took to reach is not convergence (the noisy 0.25 s mean enters and leaves
  // the band by chance).
  log = synthetic_log();
  for (record::LogRow& r : log.rows) {
    if (r.t >= 15 && r.t < 23.0) r.f_loss_hat = 0.5;
  }
  s = summarize(synthetic_scenario(), log);
  EXPECT_FALSE(s.observer.windows[0].convergence_time.has_value());
  EXPECT_EQ(s.observer.converged, std::optional<bool>(false));
  EXPECT_TRUE(held_long_enough(2.0, 2.0));
  EXPECT_FALSE(held_long_enough(2.5, 2.4));
  EXPECT_FALSE(held_long_enough(0.5, 1.9));
}

TEST(Summary, GradualFaultHasNoConvergenceAndItsErrorOverTheWholeWindow) {
  // 0.8 N over a 15 s ramp is 0.053 N/s, slower than beta: gradual. The estimate lags by 0.01 N.
  const Scenario sc = parse_scenario(
      "fault: {type: additive, shape: gradual, magnitude: 1.0, start: 15, end: 45, ramp: 15}\n",
      "g.yaml");
  record::FlightLog log = synthetic_log();
  for (record::LogRow& r : log.rows) {
    r.f_loss = sc.config.fault.profile.value(r.t) * 0.8;
    r.f_loss_hat = r.t >= 15 && r.t < 45 ? r.f_loss - 0.01 : 0.0;
  }
  const Summary s = summarize(sc, log);
  ASSERT_EQ(s.observer.windows.size(), 1u);
  const FaultWindowMetrics& w = s.observer.windows[0];
  EXPECT_EQ(w.onset_kind, OnsetKind::kGradual);
  EXPECT_FALSE(w.convergence_time.has_value());
  ASSERT_TRUE(w.rms_error_N.has_value());
  EXPECT_NEAR(*w.rms_error_N, 0.01, 1e-9);
  EXPECT_DOUBLE_EQ(w.rms_end, 45.0);  // a gradual removal is followed: the whole window counts
  EXPECT_FALSE(s.observer.converged.has_value());
  EXPECT_FALSE(s.observer.convergence_time.has_value());
  EXPECT_NEAR(w.size_N, 0.8, 0.005);  // the median on the (short) plateau around 30 s
  ASSERT_TRUE(s.observer.rms_error_ratio.has_value());
  EXPECT_NEAR(*s.observer.rms_error_ratio, 0.01 / w.size_N, 1e-9);
  const nlohmann::json j = nlohmann::json::parse(summary_json(s, false));
  EXPECT_EQ(j["observer"]["faults"][0]["onset"], "gradual");
  EXPECT_TRUE(j["observer"]["faults"][0]["convergence_time"].is_null());
  EXPECT_TRUE(j["observer"]["converged"].is_null());
  EXPECT_NEAR(j["observer"]["faults"][0]["rms_error"].get<double>(), 0.01, 1e-9);
}

TEST(Summary, CrashIsAnObjectWithTimeReasonAndWhereTheVehicleWas) {
  record::FlightLog log = synthetic_log();
  log.rows.resize(4000);  // up to 20 s
  log.crashed = true;
  log.crash_time_s = 19.996;
  log.crash_reason = "hit the ground";
  log.crash_z_m = -0.004;
  log.crash_vz_mps = -4.2;
  const Summary s = summarize(synthetic_scenario(), log);
  EXPECT_EQ(s.status, FlightStatus::kCrashed);
  ASSERT_TRUE(s.crash.has_value());
  const nlohmann::json j = nlohmann::json::parse(summary_json(s, false));
  EXPECT_EQ(j["status"], "crashed");
  EXPECT_EQ(j["complete"], false);
  EXPECT_EQ(j["crashed"], true);
  EXPECT_EQ(j["crash"]["time"], 19.996);
  EXPECT_EQ(j["crash"]["reason"], "hit the ground");
  EXPECT_EQ(j["crash"]["z"], -0.004);
  EXPECT_EQ(j["crash"]["vz"], -4.2);
  // Phases after the crash were not flown: no errors, 0 samples.
  EXPECT_TRUE(j["phases"][2]["rms_ez"].is_null());
  EXPECT_EQ(j["phases"][2]["samples"], 0);
  // The estimate was in the band from 15.88 s, but the flight ended before the horizon (30 s).
  EXPECT_TRUE(j["observer"]["faults"][0]["convergence_time"].is_null());
}

// The metrics come from every controller step, not from the log: a decimated log (here one row in
// 10^6, i.e. the first step only) gives the same summary to the bit, and a phase shorter than a log
// interval is measured.
TEST(Summary, MetricsComeFromEveryControllerStepWhateverTheLogDecimation) {
  const std::string base =
      "duration: 20\n"
      "fault: {type: additive, magnitude: 1.0, start: 5, end: 16}\n"
      "compensation: {off: 12}\n"
      "phases: [[0, 5], [4.99, 5], [5, 12], [12, 20]]\n";
  const Scenario every = parse_scenario(base, "every.yaml");
  const Scenario sparse = parse_scenario(base + "log: {decimation: 1000000}\n", "sparse.yaml");
  const RunResult a = run_scenario(every);
  const RunResult b = run_scenario(sparse);
  EXPECT_EQ(a.log.rows.size(), 4000u);
  EXPECT_EQ(b.log.rows.size(), 1u);
  EXPECT_EQ(b.summary.rows, 1u);
  Summary b_as_a = b.summary;
  b_as_a.rows = a.summary.rows;
  EXPECT_EQ(summary_json(b_as_a, false), summary_json(a.summary, false));
  ASSERT_EQ(b.summary.phases.size(), 4u);
  EXPECT_EQ(b.summary.phases[1].samples, 2u);  // the steps at 4.990 and 4.995 s
  EXPECT_GT(b.summary.phases[1].rms_ez, 0.0);
  ASSERT_EQ(b.summary.observer.windows.size(), 1u);
  EXPECT_GT(b.summary.observer.windows[0].size_N, 0.5);  // M a = 0.8 N, measured on every step
  ASSERT_TRUE(b.summary.observer.rms_error_window_N.has_value());
  // Logs dropped altogether: the same metrics again.
  const RunResult c = run_scenario(every, {nullptr, false});
  EXPECT_TRUE(c.log.rows.empty());
  EXPECT_EQ(summary_json(c.summary, false), summary_json(a.summary, false));
}

// A phase that contains no controller step, and a flight that logged nothing there, report null
// errors, never a perfect 0.
TEST(Summary, APhaseWithoutAControllerStepHasNoErrors) {
  const Scenario s =
      parse_scenario("duration: 6\nphases: [[4.999, 5]]\nlog: {decimation: 1000000}\n", "p.yaml");
  const RunResult r = run_scenario(s);
  ASSERT_EQ(r.summary.phases.size(), 1u);
  EXPECT_EQ(r.summary.phases[0].samples, 0u);
  const nlohmann::json j = nlohmann::json::parse(summary_json(r.summary, false));
  EXPECT_TRUE(j["phases"][0]["rms_ez"].is_null());
  EXPECT_TRUE(j["phases"][0]["max_abs_ez"].is_null());
}

// The height error after a fault's onset and after its removal: the max of |e_z| over the 5 s from
// the onset (15 s) and from the start of the removal (end - ramp = 45 - 0.1 = 44.9 s), and nothing
// outside them counts.
record::FlightLog response_log() {
  record::FlightLog log = synthetic_log();
  auto at = [&](double t) -> record::LogRow& {
    return log.rows[static_cast<std::size_t>(std::lround(t / 0.005))];
  };
  for (record::LogRow& r : log.rows) r.ez = 0.01;
  at(14.995).ez = 0.8;   // just before the onset
  at(17.0).ez = 0.3;     // inside [15, 20)
  at(19.995).ez = -0.4;  // the last step inside: the answer after the onset
  at(20.0).ez = 0.9;     // the first step after
  at(44.85).ez = 0.7;    // before the removal begins
  at(46.0).ez = -0.25;
  at(49.85).ez = -0.35;  // inside [44.9, 49.9): the answer after the removal
  at(50.0).ez = 0.95;    // after
  return log;
}

TEST(Summary, MaxHeightErrorInTheFiveSecondsAfterOnsetAndAfterRemoval) {
  const Summary s = summarize(synthetic_scenario(), response_log());
  ASSERT_EQ(s.fault_response.size(), 1u);
  const FaultResponseMetrics& m = s.fault_response[0];
  EXPECT_EQ(m.onset, 15.0);
  ASSERT_TRUE(m.removal.has_value());
  EXPECT_NEAR(*m.removal, 44.9, 1e-12);
  ASSERT_TRUE(m.max_abs_ez_after_onset.has_value());
  EXPECT_EQ(*m.max_abs_ez_after_onset, 0.4);
  ASSERT_TRUE(m.max_abs_ez_after_removal.has_value());
  EXPECT_EQ(*m.max_abs_ez_after_removal, 0.35);
  const nlohmann::json j = nlohmann::json::parse(summary_json(s, false));
  EXPECT_EQ(j["fault_response"][0]["start"], 15.0);
  EXPECT_EQ(j["fault_response"][0]["max_abs_ez_after_onset"], 0.4);
  EXPECT_EQ(j["fault_response"][0]["max_abs_ez_after_removal"], 0.35);
  // The steady-state accuracy figure is rms_error_ratio: e_f = 0.8 exp(-(t - 15) / 0.2) after
  // convergence, over a fault of 0.8 N.
  ASSERT_TRUE(s.observer.rms_error_ratio.has_value());
  EXPECT_NEAR(*s.observer.rms_error_ratio, *s.observer.rms_error_N / 0.8, 1e-15);
}

TEST(Summary, MaxHeightErrorIsNullWhenTheFlightEndsFirstOrTheFaultIsNotRemoved) {
  record::FlightLog crashed = response_log();
  crashed.rows.resize(3600);  // up to 18 s: the 5 s after the onset were not all flown
  crashed.crashed = true;
  crashed.crash_time_s = 17.995;
  crashed.crash_reason = "hit the ground";
  const Summary c = summarize(synthetic_scenario(), crashed);
  ASSERT_EQ(c.fault_response.size(), 1u);
  EXPECT_FALSE(c.fault_response[0].max_abs_ez_after_onset.has_value());
  EXPECT_FALSE(c.fault_response[0].max_abs_ez_after_removal.has_value());
  // A fault that lasts to the end of the flight has no removal.
  const Scenario to_end =
      parse_scenario("fault: {type: additive, magnitude: 1.0, start: 15, end: 60}\n", "e.yaml");
  const Summary e = summarize(to_end, response_log());
  ASSERT_EQ(e.fault_response.size(), 1u);
  EXPECT_EQ(e.fault_response[0].max_abs_ez_after_onset, 0.4);
  EXPECT_FALSE(e.fault_response[0].removal.has_value());
  const nlohmann::json j = nlohmann::json::parse(summary_json(e, false));
  EXPECT_TRUE(j["fault_response"][0]["removal"].is_null());
  EXPECT_TRUE(j["fault_response"][0]["max_abs_ez_after_removal"].is_null());
  // A removal less than 5 s before the end: its 5 s are not flown.
  const Scenario late =
      parse_scenario("fault: {type: additive, magnitude: 1.0, start: 15, end: 58}\n", "l.yaml");
  const Summary l = summarize(late, response_log());
  ASSERT_TRUE(l.fault_response[0].removal.has_value());
  EXPECT_NEAR(*l.fault_response[0].removal, 57.9, 1e-12);
  EXPECT_FALSE(l.fault_response[0].max_abs_ez_after_removal.has_value());
}

TEST(Summary, HeightErrorAfterAFaultIsMeasuredWithoutAnObserverToo) {
  const Scenario pid = parse_scenario(
      "controller: cascaded-pid\nfault: {type: additive, magnitude: 1.0}\n", "pid.yaml");
  const Summary s = summarize(pid, response_log());
  EXPECT_TRUE(s.observer.windows.empty());
  ASSERT_EQ(s.fault_response.size(), 1u);
  EXPECT_EQ(s.fault_response[0].max_abs_ez_after_onset, 0.4);
  EXPECT_EQ(s.fault_response[0].max_abs_ez_after_removal, 0.35);
  // No fault: no entry.
  EXPECT_TRUE(summarize(parse_scenario("{}", "none.yaml"), response_log()).fault_response.empty());
}

}  // namespace
}  // namespace supertwist::experiment
