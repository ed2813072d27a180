// Flights flown in lock-step (LockstepFlights, ClosedLoop::step_together) are the flights flown
// alone, bit for bit: every summary value and every log row.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "supertwist/experiment/campaign.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/summary.hpp"

namespace supertwist::experiment {
namespace {

std::vector<std::filesystem::path> yaml_files(const std::string& folder) {
  std::vector<std::filesystem::path> files;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(SUPERTWIST_SOURCE_DIR) + "/" + folder)) {
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The paper's flights (and the abrupt one with attitude setpoints, and with the state predictor),
// the examples and the first runs of every shipped campaign, each cut to 5-13 s: flights of
// different vehicles, faults, winds, batteries, calibrations, controllers, setpoints and lengths
// (so that lanes empty and refill at different ticks).
std::vector<Scenario> paper_and_examples() {
  std::vector<Scenario> out;
  for (const auto& f : yaml_files("scenarios/paper")) out.push_back(load_scenario(f.string()));
  out.push_back(out.front());
  out.back().config.setpoint = SetpointInterface::kAttitude;
  out.push_back(out.front());
  out.back().config.predict = true;
  for (const auto& f : yaml_files("examples")) out.push_back(load_scenario(f.string()));
  return out;
}

std::vector<Scenario> mixed_flights() {
  std::vector<Scenario> out = paper_and_examples();
  for (const auto& f : yaml_files("campaigns")) {
    const Campaign c = load_campaign(f.string());
    for (std::size_t i = 0; i < std::min<std::size_t>(c.runs, 3); ++i) {
      try {
        out.push_back(scenario_for(c, sample_run(c, i)));
      } catch (const ScenarioError&) {  // an invalid sample is not a flight
      }
    }
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    Scenario& s = out[k];
    s.config.duration_s = std::min(s.config.duration_s, 5.0 + static_cast<Scalar>(k % 5) * 2.0);
  }
  return out;
}

::testing::AssertionResult same_log(const record::FlightLog& a, const record::FlightLog& b) {
  if (a.rows.size() != b.rows.size())
    return ::testing::AssertionFailure() << a.rows.size() << " rows vs " << b.rows.size();
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    for (std::size_t i = 0; i < record::LogRow::kColumnCount; ++i) {
      const Scalar x = a.rows[r].value(i), y = b.rows[r].value(i);
      if (std::memcmp(&x, &y, sizeof x) != 0) {
        return ::testing::AssertionFailure()
               << "row " << r << " column " << record::LogRow::kColumns[i] << ": " << x << " vs "
               << y;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(Lockstep, FlightsFlownTogetherAreBitForBitThoseFlownAlone) {
  const std::vector<Scenario> flights = mixed_flights();
  ASSERT_GE(flights.size(), 30u);
  const std::vector<RunResult> alone = run_scenarios(flights, 1, {}, {}, 1);
  for (const std::size_t width : {3u, 8u}) {
    std::vector<int> reported(flights.size(), 0);
    std::size_t last_done = 0;
    const std::vector<RunResult> together = run_scenarios(
        flights, 1,
        [&](std::size_t i, std::size_t done, std::size_t total) {
          ++reported[i];
          EXPECT_EQ(done, last_done + 1);
          EXPECT_EQ(total, flights.size());
          last_done = done;
        },
        {}, width);
    EXPECT_EQ(std::count(reported.begin(), reported.end(), 1),
              static_cast<std::ptrdiff_t>(flights.size()))
        << "each flight reported once";
    ASSERT_EQ(together.size(), alone.size());
    for (std::size_t i = 0; i < flights.size(); ++i) {
      EXPECT_EQ(summary_json(together[i].summary, false), summary_json(alone[i].summary, false))
          << flights[i].name << ", " << width << " at a time";
      EXPECT_TRUE(same_log(together[i].log, alone[i].log))
          << flights[i].name << ", " << width << " at a time";
    }
  }
}

TEST(Lockstep, CampaignRowsAreTheSameWhateverTheLockstepAndTheThreads) {
  const Campaign c = load_campaign(std::string(SUPERTWIST_SOURCE_DIR) + "/campaigns/quick.yaml");
  std::vector<std::size_t> runs(12);  // of its 24
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i] = i;
  const std::vector<RunRow> alone = run_campaign("", c, runs, 1, {}, 1);
  for (const auto& [jobs, width] : {std::pair{1u, 8u}, std::pair{2u, 4u}, std::pair{2u, 8u}}) {
    std::vector<RunRow> together = run_campaign("", c, runs, jobs, {}, width);
    if (width == 4) {  // the other way in: a selection of runs, those not done, rows as they end
      together.assign(runs.size(), RunRow{});
      std::vector<bool> done(c.runs, true);  // flown already: not flown again
      for (std::size_t i : runs) done[i] = i == 5;
      const std::size_t flown = run_campaign(
          "", c, RunSelection{}, done, jobs,
          [&](const RunRow& r) {
            EXPECT_TRUE(together[r.sample.index].sample.values.empty())
                << "run " << r.sample.index << " twice";
            together[r.sample.index] = r;
          },
          width);
      EXPECT_EQ(flown, runs.size() - 1);
      together[5] = alone[5];
    }
    ASSERT_EQ(together.size(), alone.size());
    for (std::size_t i = 0; i < runs.size(); ++i) {
      EXPECT_EQ(runs_csv_row(c, together[i]), runs_csv_row(c, alone[i]))
          << "run " << i << ", " << jobs << " threads, " << width << " at a time";
      EXPECT_EQ(together[i].max_abs_e, alone[i].max_abs_e) << "run " << i;  // every bit
      ASSERT_EQ(together[i].phases.size(), alone[i].phases.size());
      for (std::size_t p = 0; p < alone[i].phases.size(); ++p)
        EXPECT_EQ(together[i].phases[p].rms_ez, alone[i].phases[p].rms_ez) << "run " << i;
    }
  }
}

class NoRows final : public record::LogSink {
 public:
  void on_row(const record::LogRow&) noexcept override {}
};

TEST(Lockstep, StepTogetherAllocatesNothing) {
  std::vector<Scenario> flights = paper_and_examples();
  flights.resize(9);
  for (Scenario& s : flights) s.config.duration_s = 5.0;
  flights[4].config.duration_s = 1.0;  // ends within the ticks below: the others fly on
  std::vector<std::unique_ptr<control::Trajectory>> trajectories;
  std::vector<std::unique_ptr<ClosedLoop>> loops;
  std::vector<ClosedLoop*> ptrs;
  NoRows sink;
  for (const Scenario& s : flights) {
    trajectories.push_back(s.trajectory.make());
    loops.push_back(std::make_unique<ClosedLoop>(s.config, *trajectories.back()));
    loops.back()->set_log_sink(&sink);
    loops.back()->set_step_sink(&sink);
    loops.back()->reset();
    ptrs.push_back(loops.back().get());
  }
  const test::AllocationCounter allocations;
  std::size_t running = 0;
  for (int tick = 0; tick < 3000; ++tick) running = ClosedLoop::step_together(ptrs);
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_EQ(running, flights.size() - 1);
  EXPECT_TRUE(loops[4]->finished());
}

TEST(Lockstep, AGroupRefusesWhatItCannotDo) {
  EXPECT_THROW(LockstepFlights(0), std::invalid_argument);
  LockstepFlights group(1);
  EXPECT_THROW((void)group.fly_until_one_ends(), std::logic_error);
  const Scenario s = parse_scenario("duration: 0.5\n", "short.yaml");
  group.add(7, s);
  EXPECT_THROW(group.add(8, s), std::logic_error);
  const auto ended = group.fly_until_one_ends();
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended[0].first, 7u);
  EXPECT_EQ(ended[0].second.summary.status, FlightStatus::kCompleted);
  EXPECT_TRUE(group.empty());
  EXPECT_THROW((void)run_scenarios({s}, 1, {}, {}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace supertwist::experiment
