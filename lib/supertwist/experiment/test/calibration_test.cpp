// The hover calibration before the mission (thrust.calibrate_hover), in-process: motors 20 %
// weaker than thrust.hover says (vehicle.motor_max_thrust 5.6 N instead of 7.0 N: the true hover
// thrust is 0.80 * 9.81 / (4 * 5.6) = 0.3504, the configured 0.2803), 5 s of calibration, short
// missions.
#include <gtest/gtest.h>

#include <string>

#include "alloc_counter.hpp"
#include "supertwist/experiment/campaign.hpp"
#include "supertwist/experiment/closed_loop.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/summary.hpp"

namespace supertwist::experiment {
namespace {

constexpr Scalar kTrueHover = 0.80 * 9.81 / (4 * 5.6);  // 0.35036

/// A 15 s circle with the paper's phases cut to it, motors 20 % weak, calibrate_hover `seconds`.
Scenario weak_motors(Scalar seconds, const std::string& extra = "") {
  return parse_scenario(
      "name: weak\nduration: 15\nphases: [[0, 15]]\n"
      "vehicle: {motor_max_thrust: 5.6}\n"
      "thrust: {hover: 0.2803, calibrate_hover: " +
          std::to_string(seconds) + "}\n" + extra,
      "weak.yaml");
}

TEST(HoverCalibration, FindsTheHoverThrustOfWeakMotorsAndTheMissionStartsAfterIt) {
  for (const char* design : {"paper", "adaptive"}) {
    SCOPED_TRACE(design);
    const Scenario s = weak_motors(5, std::string("observer: {design: ") + design + "}\n");
    const RunResult r = run_scenario(s);
    ASSERT_TRUE(r.summary.calibration.has_value());
    const control::HoverCalibrationResult& c = *r.summary.calibration;
    EXPECT_TRUE(c.accepted);
    EXPECT_NEAR(c.hover_thrust, kTrueHover, 0.02 * kTrueHover);
    EXPECT_EQ(c.configured, 0.2803);
    EXPECT_EQ(c.seconds, 5.0);
    EXPECT_EQ(c.samples, 500u);  // the second half of 5 s at 200 Hz
    EXPECT_NEAR(c.deviation, kTrueHover / 0.2803 - 1.0, 0.02);
    // The mission is the scenario's: 15 s from t = 0, the calibration not in the log or metrics.
    EXPECT_EQ(r.summary.status, FlightStatus::kCompleted);
    ASSERT_EQ(r.log.rows.size(), 3000u);
    EXPECT_EQ(r.log.rows.front().t, 0.0);
    EXPECT_EQ(r.summary.phases[0].samples, 3000u);
  }
}

// The target: after a 5 s calibration both designs meet the 0-15 s bound (RMS e_z < 0.02 m);
// without one the paper's flight sags 0.5 m (0.21 m RMS, and it crashes later on). The paper's
// design needs the settling: its observer is slow to catch the miscalibration, the vehicle sags
// meanwhile and is still 12 cm low after 5 s; the mission starts once it is back.
TEST(HoverCalibration, CalibratedFlightsMeetTheBoundAndTheUncalibratedOnesDoNot) {
  const RunResult adaptive = run_scenario(weak_motors(5, "observer: {design: adaptive}\n"));
  EXPECT_LT(adaptive.summary.phases[0].rms_ez, 0.02);
  const RunResult paper = run_scenario(weak_motors(5));
  EXPECT_LT(paper.summary.phases[0].rms_ez, 0.02);
  ASSERT_TRUE(paper.summary.calibration.has_value());
  EXPECT_TRUE(paper.summary.calibration->settled);
  EXPECT_GT(paper.summary.calibration->settle_seconds, 1.0);  // it had to wait
  EXPECT_LT(paper.summary.calibration->settle_seconds, 5.0);
  const RunResult uncalibrated = run_scenario(weak_motors(0));
  EXPECT_FALSE(uncalibrated.summary.calibration.has_value());
  EXPECT_GT(uncalibrated.summary.phases[0].rms_ez, 0.15);
}

TEST(HoverCalibration, MoreThan30PercentOffIsRefusedAndNothingIsFlown) {
  // Default motors (true hover 0.2803) told 0.2: the calibration finds +37 %.
  const Scenario s = parse_scenario(
      "name: strong\nduration: 15\nphases: [[0, 15]]\nthrust: {hover: 0.2, calibrate_hover: 5}\n",
      "strong.yaml");
  const RunResult r = run_scenario(s);
  ASSERT_TRUE(r.summary.calibration.has_value());
  const control::HoverCalibrationResult& c = *r.summary.calibration;
  EXPECT_FALSE(c.accepted);
  EXPECT_EQ(c.refusal, control::HoverRefusal::kDeviation);
  EXPECT_NEAR(c.hover_thrust, 0.2803, 0.05 * 0.2803);  // 0.2743: 5 s do not settle a climb
  EXPECT_GT(c.deviation, 0.3);
  EXPECT_LT(c.deviation, 0.45);
  EXPECT_EQ(r.summary.status, FlightStatus::kNotFlown);
  EXPECT_EQ(r.summary.failure.rfind("hover calibration refused: estimated hover thrust 0.2", 0), 0u)
      << r.summary.failure;
  EXPECT_NE(r.summary.failure.find("(allowed within 30 %)"), std::string::npos);
  EXPECT_TRUE(r.log.rows.empty());
  EXPECT_FALSE(r.summary.crashed());
  EXPECT_EQ(r.summary.phases[0].samples, 0u);
  const std::string j = summary_json(r.summary, false);
  EXPECT_NE(j.find("\"status\": \"not_flown\","), std::string::npos) << j;
  EXPECT_NE(j.find("\"calibration\": {\n    \"hover_thrust\": 0.2"), std::string::npos) << j;
  EXPECT_NE(j.find("\"configured\": 0.2,\n"), std::string::npos) << j;
  EXPECT_NE(j.find("\"accepted\": false,\n"), std::string::npos) << j;
  EXPECT_NE(j.find("\"reason\": \"estimated hover thrust 0.2"), std::string::npos) << j;
  EXPECT_NE(j.find("\"rms_ez\": null,"), std::string::npos) << j;
}

TEST(HoverCalibration, FaultsKeepTheirMissionTimes) {
  const Scenario s = weak_motors(5,
                                 "fault: {type: additive, start: 4, end: 8}\n"
                                 "motor_faults: [{motor: 2, dk: 0.1, start: 10, end: 12}]\n");
  const RunResult r = run_scenario(s);
  ASSERT_TRUE(r.summary.calibration && r.summary.calibration->accepted);
  const record::LogRow* first_fault = nullptr;
  for (const record::LogRow& row : r.log.rows) {
    if (row.fault_active != 0.0) {
      first_fault = &row;
      break;
    }
  }
  ASSERT_NE(first_fault, nullptr);
  EXPECT_DOUBLE_EQ(first_fault->t, 4.0);
  ASSERT_EQ(r.summary.observer.windows.size(), 2u);
  EXPECT_EQ(r.summary.observer.windows[0].onset, 4.0);
  EXPECT_EQ(r.summary.observer.windows[1].onset, 10.0);
  // The mission times are those of an uncalibrated run, to the bit.
  const RunResult plain = run_scenario(weak_motors(0));
  ASSERT_EQ(plain.log.rows.size(), r.log.rows.size());
  for (std::size_t i = 0; i < r.log.rows.size(); i += 997)
    EXPECT_EQ(r.log.rows[i].t, plain.log.rows[i].t);
}

TEST(HoverCalibration, TheScenarioKeyIsWrittenOnlyWhenOn) {
  const std::string off = emit_scenario(parse_scenario("{}", "test.yaml"));
  EXPECT_EQ(off.find("calibrate_hover"), std::string::npos);
  const Scenario on = weak_motors(5);
  const std::string text = emit_scenario(on);
  EXPECT_NE(text.find("\n  calibrate_hover: 5\n"), std::string::npos);
  EXPECT_EQ(emit_scenario(parse_scenario(text, "emitted.yaml")), text);
  const std::string j =
      summary_json(run_scenario(parse_scenario("duration: 1", "t.yaml")).summary, false);
  EXPECT_EQ(j.find("calibration"), std::string::npos);
}

TEST(HoverCalibration, NeedsTheObserverOfTheSTCControllers) {
  for (const char* kind : {"cascaded-pid", "inertial-sto"}) {
    try {
      parse_scenario(std::string("controller: ") + kind + "\nthrust: {calibrate_hover: 5}\n",
                     "c.yaml");
      ADD_FAILURE() << kind << " accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("c.yaml:2:27: thrust.calibrate_hover: needs the "
                                            "paper's observer: controller stc-sto or stc-only",
                                            0),
                0u)
          << e.what();
    }
  }
  EXPECT_NO_THROW(parse_scenario("controller: stc-only\nthrust: {calibrate_hover: 5}\n", "c.yaml"));
}

TEST(HoverCalibration, CalibrationAndItsEndAllocateNothing) {
  const Scenario s = weak_motors(5);
  const std::unique_ptr<control::Trajectory> traj = s.trajectory.make();
  ClosedLoop loop(s.config, *traj);
  loop.step();
  const supertwist::test::AllocationCounter counter;
  // 5 s of calibration, its end, the settling, then 0.5 s of mission.
  for (int k = 0; k < 20000 && loop.log().rows.size() < 101; ++k) loop.step();
  EXPECT_EQ(counter.count(), 0u);
  ASSERT_TRUE(loop.calibration().has_value());
  EXPECT_TRUE(loop.calibration()->accepted);
  EXPECT_TRUE(loop.calibration()->settled);
  EXPECT_EQ(loop.log().rows.size(), 101u);  // t = 0 to 0.5 s of the mission at 200 Hz
  EXPECT_DOUBLE_EQ(loop.log().rows.front().t, 0.0);
}

// In a campaign, a run whose calibration is refused is not a flight: an invalid sample, saying why.
// Here 2 s are too short for the observer to catch the 29 % "loss" of thrust.hover 0.2: the
// estimate is still moving (accepted, it would crash the vehicle a second later).
TEST(HoverCalibration, ARefusedRunOfACampaignIsAnInvalidSample) {
  const Campaign c = parse_campaign(
      "runs: 2\nscenario: {duration: 2, phases: [[0, 2]], thrust: {calibrate_hover: 2}}\n"
      "parameters:\n  thrust.hover: {grid: [0.2803, 0.2]}\n",
      "c.yaml", ".");
  const RunRow ok = run_campaign_run(c, 0);
  const RunRow refused = run_campaign_run(c, 1);
  EXPECT_TRUE(ok.valid);
  EXPECT_FALSE(ok.crashed);
  EXPECT_FALSE(refused.valid);
  EXPECT_EQ(refused.error.rfind("hover calibration refused: the estimate had not settled: it moved "
                                "by +4.6 % of the configured 0.2000",
                                0),
            0u)
      << refused.error;
}

}  // namespace
}  // namespace supertwist::experiment
