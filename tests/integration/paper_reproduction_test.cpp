// The reproduction checks (experiment/reproduction.hpp): the paper's four flights in simulation
// with the default vehicle and sensor noise, no tuning beyond the paper's gains. Every assertion is
// a bound that must not get worse -- an upper bound where lower is better, a lower bound where the
// paper's claim needs a large effect -- never today's digits, so a better observer or controller
// passes. The paper's bounds that hold are asserted as stated; those that do not hold in this
// simulator (README, "Reproducing the paper: where it differs") are asserted at a margin above
// what is measured, with the measurement and the reason next to each.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "supertwist/experiment/reproduction.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/table1.hpp"

namespace supertwist::experiment {
namespace {

struct Flights {
  std::vector<Scenario> scenarios;
  // [0, 4): as shipped; [4, 8): noise off; [8, 12): adaptive observer; [12, 16): adaptive, noise
  // off; 16: the fault-free nominal flight.
  std::vector<RunResult> results;
};

const Flights& flights() {
  static const Flights f = [] {
    Flights out;
    for (const Table1Row& row : paper_table1()) {
      out.scenarios.push_back(parse_scenario(embedded_scenario_text(row.scenario), row.scenario));
    }
    for (std::size_t i = 0; i < 4; ++i)
      out.scenarios.push_back(noiseless_variant(out.scenarios[i]));
    for (std::size_t i = 0; i < 8; ++i) out.scenarios.push_back(adaptive_variant(out.scenarios[i]));
    out.scenarios.push_back(parse_scenario(embedded_scenario_text("nominal"), "nominal"));
    out.results = run_scenarios(out.scenarios, 0);
    return out;
  }();
  return f;
}

const Summary& noisy(std::size_t i) { return flights().results[i].summary; }
const Summary& quiet(std::size_t i) { return flights().results[4 + i].summary; }
const Summary& adaptive_noisy(std::size_t i) { return flights().results[8 + i].summary; }
const Summary& adaptive_quiet(std::size_t i) { return flights().results[12 + i].summary; }
const Summary& nominal() { return flights().results[16].summary; }

TEST(PaperReproduction, CompensatedFaultPhaseIsAtOrBelowTableOne) {
  for (std::size_t i = 0; i < 4; ++i) {
    const Table1Row& row = paper_table1()[i];
    ASSERT_FALSE(noisy(i).crashed()) << row.scenario;
    ASSERT_FALSE(quiet(i).crashed()) << row.scenario;
    EXPECT_LE(noisy(i).phases[1].rms_ez, row.paper[1]) << row.scenario;
  }
}

TEST(PaperReproduction, SwitchingCompensationOffMattersAtLeastThreefold) {
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_GE(noisy(i).phases[2].rms_ez, 3.0 * noisy(i).phases[1].rms_ez)
        << paper_table1()[i].scenario;
  }
}

TEST(PaperReproduction, FaultFreePhaseIsBelowTwoCentimetres) {
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_LT(noisy(i).phases[0].rms_ez, 0.02) << paper_table1()[i].scenario;
}

TEST(PaperReproduction, AbruptFaultsAreAbruptAndGradualFaultsGradual) {
  // Onset faster than beta = 0.825 N/s: abrupt (0.8 N in 0.1 s); slower: gradual (0.8 N in 15 s).
  for (std::size_t i = 0; i < 4; ++i) {
    const OnsetKind want = i % 2 == 0 ? OnsetKind::kAbrupt : OnsetKind::kGradual;
    ASSERT_EQ(noisy(i).observer.windows.size(), 1u);
    EXPECT_EQ(noisy(i).observer.windows[0].onset_kind, want) << paper_table1()[i].scenario;
    EXPECT_EQ(quiet(i).observer.windows[0].onset_kind, want) << paper_table1()[i].scenario;
  }
}

TEST(PaperReproduction, ObserverErrorWithDefaultNoiseIsBelowTwentyPercent) {
  for (std::size_t i = 0; i < 4; ++i) {
    // With noise the strict convergence criterion is not met (below), so the RMS over the whole
    // fault window, onset transient included (stricter than "after convergence"), is asserted.
    // Measured: 15.0 %, 13.4 %, 13.1 %, 11.7 %.
    const ObserverMetrics& o = noisy(i).observer;
    ASSERT_FALSE(o.windows.empty());
    ASSERT_TRUE(o.rms_error_window_N.has_value());
    EXPECT_LE(*o.rms_error_window_N / o.windows[0].size_N, 0.20) << paper_table1()[i].scenario;
  }
}

TEST(PaperReproduction, WithDefaultNoiseConvergenceIsReportedAsMeasured) {
  // The ±5 % band must hold from t_c to the compensation switch at 30 s, for at least 2 s and at
  // least as long as it took to get there. With default noise neither abrupt flight does today:
  // abrupt additive enters the band last at 29.42 s (0.58 s before the switch), abrupt
  // effectiveness at 27.8 s (12.8 s after the onset, held 2.2 s). Asserted: the report is
  // consistent either way -- not converged means no convergence time and no error after
  // convergence; converged means both, within the fault window -- and the whole window's error is
  // always defined.
  for (std::size_t i : {0u, 2u}) {
    const std::string& name = paper_table1()[i].scenario;
    const ObserverMetrics& m = noisy(i).observer;
    ASSERT_TRUE(m.converged.has_value()) << name;
    EXPECT_EQ(m.convergence_time.has_value(), *m.converged) << name;
    EXPECT_EQ(m.windows[0].convergence_time.has_value(), *m.converged) << name;
    EXPECT_EQ(m.rms_error_N.has_value(), *m.converged) << name;
    if (*m.converged) {
      EXPECT_LT(*m.convergence_time, 30.0 - 15.0) << name;  // onset 15 s, switch 30 s
    }
    ASSERT_TRUE(m.rms_error_window_N.has_value()) << name;
  }
  // Gradual faults: convergence is not defined; the error over the whole window is reported
  // (measured 13.4 % and 11.7 %; the bound is the paper-level claim of a useful estimate).
  for (std::size_t i : {1u, 3u}) {
    const ObserverMetrics& g = noisy(i).observer;
    EXPECT_FALSE(g.converged.has_value()) << paper_table1()[i].scenario;
    EXPECT_FALSE(g.convergence_time.has_value()) << paper_table1()[i].scenario;
    ASSERT_TRUE(g.rms_error_ratio.has_value()) << paper_table1()[i].scenario;
    EXPECT_LE(*g.rms_error_ratio, 0.20) << paper_table1()[i].scenario;
  }
}

TEST(PaperReproduction, ConvergenceChecksReportWhatWasMeasured) {
  // The check "convergence <= 1.5 s" passes exactly when the measured time is within it; a flight
  // that never converges fails it and says "not converged" (the case today with default noise).
  const std::vector<ReproductionCheck> c =
      check_reproduction(paper_table1()[0], noisy(0), quiet(0));
  const std::optional<double>& t = noisy(0).observer.convergence_time;
  bool seen = false;
  for (const ReproductionCheck& k : c) {
    if (k.what == "observer convergence after the abrupt fault <= 1.5 s") {
      // The paper's design: a measurement with its reason, never a failed check.
      seen = true;
      EXPECT_TRUE(k.measurement);
      EXPECT_FALSE(k.reason.empty());
      if (!t.has_value()) {
        EXPECT_EQ(k.measured_text, "not converged");
        EXPECT_NE(format_checks(c).find("MEAS paper    abrupt_additive"), std::string::npos)
            << format_checks(c);
        EXPECT_NE(format_checks(c).find("not converged <= 1.5000"), std::string::npos)
            << format_checks(c);
      }
    }
  }
  EXPECT_TRUE(seen);
  // A gradual flight has no convergence check at all.
  for (const ReproductionCheck& k : check_reproduction(paper_table1()[1], noisy(1), quiet(1))) {
    EXPECT_EQ(k.what.find("convergence"), std::string::npos) << k.what;
  }
}

TEST(PaperReproduction, ObserverWithNoiseOffConvergesAndStaysAccurate) {
  // Measured (noise off, latency and 120 Hz hold kept): convergence 1.51 s (abrupt additive) and
  // 1.74 s (abrupt effectiveness) against the paper's 1.5 s; RMS error after convergence (gradual:
  // over the window) 3.1-4.1 % against 2 %. The floor is physical: v1 climbs at beta = 0.825 N/s
  // towards ~0.8 N (>= 0.97 s), the 0.25 s mean adds its own lag, and the observer integrates the
  // *commanded* thrust while the motors lag 25 ms and the velocity arrives 10 ms late at 120 Hz
  // (with mocap at 1 kHz and no latency the error falls to 3.1 %, to 1.7 % over the compensated
  // plateau).
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string& name = paper_table1()[i].scenario;
    const ObserverMetrics& o = quiet(i).observer;
    if (i % 2 == 0) {  // abrupt
      ASSERT_EQ(o.converged, std::optional<bool>(true)) << name;
      ASSERT_TRUE(o.convergence_time.has_value()) << name;
      EXPECT_LE(*o.convergence_time, 1.9) << name;
    } else {  // gradual: tracked from the start, no convergence time
      EXPECT_FALSE(o.converged.has_value()) << name;
      EXPECT_FALSE(o.convergence_time.has_value()) << name;
    }
    ASSERT_TRUE(o.rms_error_ratio.has_value()) << name;
    EXPECT_LE(*o.rms_error_ratio, 0.05) << name;
  }
}

TEST(PaperReproduction, ObserverWithDefaultNoiseHoldsATwelvePercentBandAfterTwoSeconds) {
  // With the default 1 cm/s velocity noise the 0.25 s mean of f_loss - f̂_loss wanders up to about
  // 10 % of the fault's size (the noise enters through alpha sig(e_v) and the sign of e_v drives
  // v1 in a random walk), so the ±5 % criterion never holds for good. What must hold: from 2 s
  // after an abrupt onset until compensation is switched off, the 0.25 s mean stays within ±12 %
  // (measured: 10.7 % abrupt additive, 8.2 % abrupt effectiveness; a quieter observer passes).
  for (std::size_t i : {0u, 2u}) {
    const std::vector<record::LogRow>& rows = flights().results[i].log.rows;
    const double size = noisy(i).observer.windows[0].size_N;
    double worst = 0.0;
    for (std::size_t k = 50; k < rows.size(); ++k) {
      if (rows[k].t < 17.0 || rows[k].t >= 30.0) continue;
      double acc = 0.0;
      for (std::size_t j = k - 49; j <= k; ++j) acc += rows[j].f_loss - rows[j].f_loss_hat;
      worst = std::max(worst, std::abs(acc / 50.0));
    }
    EXPECT_LE(worst, 0.12 * size) << paper_table1()[i].scenario;
  }
}

TEST(PaperReproduction, TheAdaptiveObserverMeetsItsChecks) {
  // The same four flights with observer.design: adaptive: every check passes (the convergence
  // after an abrupt fault, at most 0.5 s, measured 0.40 s and 0.475 s with the default noise).
  for (std::size_t i = 0; i < 4; ++i) {
    const Table1Row& row = paper_table1()[i];
    const std::vector<ReproductionCheck> c =
        check_adaptive(row, adaptive_noisy(i), adaptive_quiet(i), noisy(i), nominal());
    ASSERT_GE(c.size(), 4u) << row.scenario;  // 6 for an abrupt fault (convergence twice)
    for (const ReproductionCheck& k : c) {
      EXPECT_EQ(k.design, "adaptive");
      if (k.what == "observer convergence after the abrupt fault <= 0.5 s") {
        ASSERT_TRUE(k.measured_text.empty()) << row.scenario << ": " << k.measured_text;
      }
      EXPECT_TRUE(k.pass) << row.scenario << ": " << k.what << ": " << k.measured << " vs "
                          << k.bound;
    }
    // The 15-30 s check is a measurement exactly for the gradual faults, whose paper-design value
    // is the fault-free flight's.
    const bool gradual = !adaptive_noisy(i).observer.has_abrupt();
    bool half_seen = false;
    for (const ReproductionCheck& k : c) {
      if (k.what != "RMS e_z 15-30 s <= half the paper design's") continue;
      half_seen = true;
      EXPECT_EQ(k.measurement, gradual) << row.scenario;
      if (gradual) {
        EXPECT_NEAR(noisy(i).phases[1].rms_ez, nominal().phases[1].rms_ez, 5e-4);
      }
    }
    EXPECT_TRUE(half_seen) << row.scenario;
  }
  // The reproduction itself is untouched: the paper design's flights are the ones Table I reports.
  EXPECT_NE(flights().scenarios[8].name, flights().scenarios[0].name);
  EXPECT_EQ(flights().scenarios[0].config.controller.observer.design,
            control::ObserverDesign::kPaper);
}

}  // namespace
}  // namespace supertwist::experiment
