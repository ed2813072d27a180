#include "supertwist/experiment/summary.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>

namespace supertwist::experiment {
namespace {

// A synthetic 60 s log at 200 Hz: e_z = 0.01 in 0-15 s, 0.02 in 15-30, 0.1 in 30-45, 0 after;
// e_x = 0.03 everywhere. An abrupt 0.8 N fault in 15-45 s whose estimate approaches it as
// f̂ = 0.8 (1 - exp(-(t - 15) / 0.2)), so the error e_f = 0.8 exp(-(t-15)/0.2).
Scenario synthetic_scenario() {
  Scenario s = parse_scenario("fault: {type: additive, magnitude: 1.0}\n", "synthetic.yaml");
  return s;
}

sim::FlightLog synthetic_log() {
  sim::FlightLog log;
  for (int k = 0; k < 12000; ++k) {
    sim::LogRow r;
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
  EXPECT_NEAR(s.observer.windows[0].size_N, 0.8, 1e-12);
  // The 0.25 s trailing mean of 0.8 exp(-tau/0.2) over [tau-0.25, tau] equals
  // 0.8 * 0.2/0.25 * exp(-tau/0.2) (e^{0.25/0.2} - 1); it falls below 0.04 N at
  // tau = 0.2 ln(0.8 * 0.8 * (e^1.25 - 1) / 0.04) = 0.8757 s (to the 5 ms grid: 0.880 s).
  const double tau = 0.2 * std::log(0.8 * 0.8 * (std::exp(1.25) - 1.0) / 0.04);
  EXPECT_NEAR(s.observer.convergence_time, tau, 0.006);
  EXPECT_TRUE(s.observer.converged);
  // Error after convergence: RMS of 0.8 exp(-tau/0.2) from 0.88 s to the end of the window, over
  // the samples up to the start of the abrupt removal (44.9 s).
  EXPECT_GT(s.observer.rms_error_N, 0.0);
  EXPECT_LT(s.observer.rms_error_N, 0.003);
  EXPECT_NEAR(s.observer.windows[0].rms_end, 44.9, 1e-12);
}

TEST(Summary, NoFaultMeansNullObserverFiguresInJson) {
  const Scenario s = parse_scenario("{}", "none.yaml");
  const nlohmann::json j = nlohmann::json::parse(summary_json(summarize(s, synthetic_log()), false));
  EXPECT_TRUE(j["observer"]["rms_error"].is_null());
  EXPECT_TRUE(j["observer"]["convergence_time"].is_null());
  EXPECT_FALSE(j.contains("timing"));
  EXPECT_EQ(j["phases"].size(), 4u);
  for (const char* key : {"t0", "t1", "rms_ez", "rms_e", "max_abs_ez"}) EXPECT_TRUE(j["phases"][0].contains(key));
}

TEST(Summary, EstimateThatNeverSettlesHasNoConvergenceTime) {
  sim::FlightLog log = synthetic_log();
  for (sim::LogRow& r : log.rows) {
    if (r.t > 20 && r.t < 29) r.f_loss_hat = 0.5;  // wrong for a long time before the horizon (30 s)
    if (r.t >= 29 && r.t < 30) r.f_loss_hat = 0.0;
  }
  const Summary s = summarize(synthetic_scenario(), log);
  // Settles again only after 30 s, the compensation switch, which ends the horizon.
  EXPECT_FALSE(s.observer.converged);
  const nlohmann::json j = nlohmann::json::parse(summary_json(s));
  EXPECT_TRUE(j["observer"]["convergence_time"].is_null());
  EXPECT_TRUE(j["timing"].contains("wall_time_s"));
}

}  // namespace
}  // namespace supertwist::experiment
