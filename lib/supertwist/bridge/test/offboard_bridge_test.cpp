#include "supertwist/bridge/offboard_bridge.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "bridge_rig.hpp"
#include "supertwist/bridge/offboard_runtime.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/summary.hpp"

namespace supertwist::bridge {
namespace {

using namespace mavlink;  // the MAVLink vocabulary: messages, codec, PacketIo, Clock

using testing::kStrangerAddr;
using testing::kVehicleAddr;
using testing::Rig;
using testing::short_scenario;

OffboardBridgeParams armed_params() {
  OffboardBridgeParams p;
  p.arm = true;
  return p;
}

bool in_mission(const Rig& r) { return r.bridge.phase() == BridgePhase::kMission; }

using testing::mission_of;

/// The outcome has `status`, its failure text contains `needle`, and `fly` would exit `exit`.
void expect_outcome(const OffboardBridge& b, MissionStatus status, const std::string& needle,
                    int exit) {
  const BridgeOutcome o = b.outcome();
  EXPECT_STREQ(to_string(o.status), to_string(status)) << o.failure;
  if (needle.empty()) {
    EXPECT_EQ(o.failure, "");
  } else {
    EXPECT_NE(o.failure.find(needle), std::string::npos) << o.failure;
  }
  EXPECT_EQ(fly_exit_status(o), exit) << o.failure;
}

TEST(OffboardBridge, StartsUpInPx4Order) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  std::int64_t first_sp = -1, set_mode = -1, arm = -1;
  std::size_t sp_before_mode = 0;
  std::int64_t last_sp = -1, max_gap = 0;
  for (const auto& s : r.recorder.sent) {
    if (s.frame.msgid == SetAttitudeTarget::kSpec.id) {
      if (first_sp < 0) first_sp = s.t_ns;
      if (set_mode < 0) {
        ++sp_before_mode;
        if (last_sp >= 0) max_gap = std::max(max_gap, s.t_ns - last_sp);
        last_sp = s.t_ns;
      }
    }
    if (s.frame.msgid == CommandLong::kSpec.id) {
      CommandLong c;
      decode(s.frame, c);
      if (c.command == kMavCmdDoSetMode && set_mode < 0) {
        set_mode = s.t_ns;
        EXPECT_EQ(c.param1, 1.0F);
        EXPECT_EQ(c.param2, 6.0F);
        EXPECT_EQ(c.target_system, 1);
        EXPECT_EQ(c.target_component, 1);
      }
      if (c.command == kMavCmdComponentArmDisarm && arm < 0) {
        arm = s.t_ns;
        EXPECT_EQ(c.param1, 1.0F);
      }
    }
  }
  ASSERT_GE(first_sp, 0);
  ASSERT_GE(set_mode, 0);
  ASSERT_GE(arm, 0);
  EXPECT_GT(set_mode - first_sp, 1'000'000'000) << "PX4 needs more than 1 s of setpoints first";
  EXPECT_LT(max_gap, 500'000'000) << "the stream must be faster than 2 Hz";
  EXPECT_GT(sp_before_mode, 200U);
  EXPECT_GT(arm, set_mode) << "arm only after OFFBOARD is confirmed";
  const BridgeEvent* confirmed = r.find(BridgeEventKind::kOffboardConfirmed);
  ASSERT_NE(confirmed, nullptr);
  EXPECT_LE(confirmed->mono_ns, arm);
  EXPECT_EQ(r.vehicle.main_mode(), kPx4MainModeOffboard);
  EXPECT_TRUE(r.vehicle.armed());
  // Heartbeats at 1 Hz from the start.
  std::size_t hb = 0;
  for (const auto& s : r.recorder.sent) hb += s.frame.msgid == Heartbeat::kSpec.id ? 1 : 0;
  EXPECT_GE(hb, static_cast<std::size_t>(r.now_s() - 1.0 - 1.0));
}

TEST(OffboardBridge, NeverArmsWithoutTheArmOption) {
  OffboardBridgeParams p;  // arm = false
  p.startup_timeout_s = 4.0;
  Rig r(short_scenario(), p);
  r.run_for(5.0);
  for (const auto& s : r.recorder.sent) {
    if (s.frame.msgid != CommandLong::kSpec.id) continue;
    CommandLong c;
    decode(s.frame, c);
    EXPECT_NE(c.command, kMavCmdComponentArmDisarm) << "sent an arm command without --arm";
  }
  EXPECT_FALSE(r.vehicle.armed());
  EXPECT_EQ(r.vehicle.main_mode(), kPx4MainModeOffboard);  // OFFBOARD is requested, arming is not
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kFailed);
  EXPECT_NE(r.find(BridgeEventKind::kStartupFailed), nullptr);
  expect_outcome(r.bridge, MissionStatus::kNotFlown,
                 "start-up failed: vehicle not armed within 4.0 s", 1);
}

TEST(OffboardBridge, StartsWhenThePilotArms) {
  Rig r(short_scenario());
  ASSERT_TRUE(r.run_until([&] { return r.bridge.phase() == BridgePhase::kArming; }, 5.0));
  r.run_for(0.5);
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kArming);
  CommandLong arm;
  arm.command = kMavCmdComponentArmDisarm;
  arm.param1 = 1;
  arm.target_system = 1;
  r.inject_to_vehicle(arm, 255, 190, testing::kStrangerAddr);  // the pilot's ground station
  EXPECT_TRUE(r.run_until([&] { return in_mission(r); }, 2.0));
}

TEST(OffboardBridge, RefusesToStartFarFromTheTrajectory) {
  OffboardBridgeParams p = armed_params();
  p.max_start_distance_m = 0.5;
  Rig r(short_scenario("initial: {position: [0, 0, 1.5]}\n"), p);  // 1 m from trajectory(0)
  r.run_for(3.0);
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kFailed);
  EXPECT_NE(r.vehicle.main_mode(), kPx4MainModeOffboard);
  expect_outcome(r.bridge, MissionStatus::kNotFlown,
                 "start-up refused: vehicle 1.00 m from trajectory(0) (max 0.50 m)", 1);
}

TEST(OffboardBridge, NoVehicleIsNotFlownAndMeasuredNothing) {
  MemoryPacketIo io(testing::kBridgeAddr);  // nobody at the other end
  ManualClock clock;
  OffboardBridgeParams p = armed_params();
  p.startup_timeout_s = 1.0;
  OffboardBridge b(mission_of(short_scenario()), p, io, clock);
  for (int k = 0; k < 400 && !b.finished(); ++k) {
    clock.advance(b.period_ns());
    b.step();
  }
  ASSERT_TRUE(b.failed());
  expect_outcome(b, MissionStatus::kNotFlown,
                 "start-up failed: no vehicle (HEARTBEAT + state) within 1.0 s", 1);
  EXPECT_TRUE(b.log().rows.empty());
  // What the summary is composed from (tests/cli/fly_sitl_end_to_end.sh, case novehicle, checks
  // the summary.json `fly` writes from it).
  const FlyRunResult r = flight_result(b, LoopTimingStats{}, 1.0);
  EXPECT_EQ(r.outcome.status, MissionStatus::kNotFlown);
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_TRUE(r.log.rows.empty());
  EXPECT_TRUE(r.failed);
  EXPECT_EQ(r.final_phase, BridgePhase::kFailed);
  EXPECT_FALSE(r.vehicle.has_value());
  EXPECT_EQ(r.link.commands_sent, 0U);
  EXPECT_EQ(r.link.setpoints_sent, 0U);
  EXPECT_DOUBLE_EQ(r.period_s, 0.005);
  EXPECT_DOUBLE_EQ(r.duration_s, 20.0);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.back().kind, BridgeEventKind::kStartupFailed);
}

TEST(OffboardBridge, OffboardRefusedIsNotFlownAndSaysWhatTheVehicleAnswered) {
  OffboardBridgeParams p = armed_params();
  p.startup_timeout_s = 4.0;
  sitl::SitlParams sp;
  sp.offboard_min_stream_s = 30.0;  // this vehicle never grants OFFBOARD within the start-up
  Rig r(short_scenario(), p, sp);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 6.0));
  EXPECT_FALSE(r.vehicle.armed());
  expect_outcome(r.bridge, MissionStatus::kNotFlown,
                 "OFFBOARD not confirmed within 4.0 s (the vehicle answered: DO_SET_MODE 176 "
                 "refused: DENIED (2))",
                 1);
}

TEST(OffboardBridge, InterruptBeforeTheMissionIsNotFlown) {
  Rig r(short_scenario(), armed_params());
  r.run_for(0.5);
  r.bridge.request_land("SIGINT");
  EXPECT_TRUE(r.bridge.failed());
  EXPECT_FALSE(r.vehicle.armed());
  expect_outcome(r.bridge, MissionStatus::kNotFlown,
                 "interrupted by the user (SIGINT) before the mission started", 1);
}

TEST(OffboardBridge, StaleStateHoversWithinTheTimeoutThenLands) {
  sitl::SitlParams vp;
  vp.serve_next_flight = false;  // stay where it came down
  Rig r(short_scenario(), armed_params(), vp);
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(3.0);
  r.vehicle.set_stream_paused(true);
  const std::int64_t paused = r.clock.now_ns();
  ASSERT_TRUE(r.run_until([&] { return r.find(BridgeEventKind::kStateTimeout) != nullptr; }, 1.0));
  const BridgeEvent* hover = r.find(BridgeEventKind::kStateTimeout);
  // The age runs from the last sample's instant (TIMESYNC): it was sent at most one mocap period
  // before the pause, taken the mocap latency (10 ms) before it was sent; the bridge looks every
  // 5 ms.
  EXPECT_EQ(r.bridge.time_source(), TimeSource::kTimesync);
  const std::int64_t timeout = 250'000'000, latency = 10'000'000;
  EXPECT_LE(hover->mono_ns - paused, timeout - latency + 6'000'000);
  EXPECT_GE(hover->mono_ns - paused, timeout - latency - 9'000'000 - 2'000'000);
  EXPECT_TRUE(r.bridge.failsafe_bits() & kFailsafeStaleState);
  r.run_for(0.1);
  const SetAttitudeTarget sp = r.bridge.last_setpoint();
  EXPECT_EQ(sp.body_roll_rate, 0.0F);
  EXPECT_EQ(sp.body_pitch_rate, 0.0F);
  EXPECT_EQ(sp.body_yaw_rate, 0.0F);
  EXPECT_GT(sp.thrust, 0.2F);
  EXPECT_EQ(r.find(BridgeEventKind::kBlindLand), nullptr);
  ASSERT_TRUE(r.run_until([&] { return r.find(BridgeEventKind::kBlindLand) != nullptr; }, 1.5));
  EXPECT_NEAR(
      static_cast<double>(r.find(BridgeEventKind::kBlindLand)->mono_ns - hover->mono_ns) * 1e-9,
      1.0, 0.011);
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kBlindLanding);
  // Open loop, the vehicle comes down; the bridge ends with zero thrust.
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 10.0));
  EXPECT_EQ(r.bridge.last_setpoint().thrust, 0.0F);
  EXPECT_LT(r.vehicle.position().z(), 0.6);
  expect_outcome(r.bridge, MissionStatus::kAborted, "state lost at t = 4.2 s of 20.0 s", 1);
  // The open-loop descent is planned for the worst case; the vehicle's disarm on touchdown ends it
  // at once (no "left OFFBOARD" once the vehicle is reset for the next flight).
  const BridgeEvent* landed = r.find(BridgeEventKind::kLanded);
  ASSERT_NE(landed, nullptr);
  EXPECT_EQ(landed->text, "vehicle disarmed: landed");
  EXPECT_TRUE(r.vehicle.touched_down());
  EXPECT_EQ(r.find(BridgeEventKind::kOffboardLost), nullptr);
}

TEST(OffboardBridge, StateBackBeforeLandAfterResumesTheMission) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(2.0);
  r.vehicle.set_stream_paused(true);
  r.run_for(0.4);
  r.vehicle.set_stream_paused(false);
  r.run_for(0.2);
  EXPECT_NE(r.find(BridgeEventKind::kStateTimeout), nullptr);
  EXPECT_NE(r.find(BridgeEventKind::kStateRecovered), nullptr);
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kMission);
  EXPECT_EQ(r.bridge.failsafe_bits() & kFailsafeStaleState, 0);
}

TEST(OffboardBridge, NonFiniteStateResetsTheControllerAndIsDropped) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(6.0);  // into the fault: the observer holds an estimate
  ASSERT_GT(r.bridge.controller().command().f_loss_hat_N, 0.4);
  Odometry bad = odometry_from_state(VehicleState{}, 0, 0);
  bad.x = std::numeric_limits<float>::quiet_NaN();
  r.inject_to_bridge(bad, 1, 1, kVehicleAddr);
  const auto rejected = r.bridge.link_stats().rejected_states;
  r.run_for(0.005);
  EXPECT_NE(r.find(BridgeEventKind::kNonFiniteState), nullptr);
  EXPECT_EQ(r.bridge.link_stats().rejected_states, rejected + 1);
  // Reset: the observer starts again from zero (its first estimates are small).
  EXPECT_LT(std::abs(r.bridge.controller().command().f_loss_hat_N), 0.3);
  EXPECT_TRUE(std::isfinite(r.bridge.last_setpoint().thrust));
}

TEST(OffboardBridge, EstimatorResetCounterChangeResetsTheController) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(1.0);
  VehicleState s;
  s.x_W = r.vehicle.position();
  r.inject_to_bridge(odometry_from_state(s, 0, 7), 1, 1, kVehicleAddr);
  r.run_for(0.005);
  const BridgeEvent* e = r.find(BridgeEventKind::kEstimatorReset);
  ASSERT_NE(e, nullptr);
  EXPECT_NE(e->text.find("0 -> 7"), std::string::npos) << e->text;
}

TEST(OffboardBridge, LeavingOffboardFreezesTheControllerAndNeverFightsThePilot) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(6.0);
  CommandLong posctl;
  posctl.command = kMavCmdDoSetMode;
  posctl.param1 = 1;
  posctl.param2 = sitl::kPx4MainModePosctl;
  posctl.target_system = 1;
  r.inject_to_vehicle(posctl, 255, 190, kStrangerAddr);  // the pilot switches to Position mode
  ASSERT_TRUE(r.run_until([&] { return r.find(BridgeEventKind::kOffboardLost) != nullptr; }, 0.1));
  const std::size_t sent_before = r.recorder.sent.size();
  r.run_for(0.02);
  const control::Command frozen = r.bridge.controller().command();
  r.run_for(2.0);
  const control::Command later = r.bridge.controller().command();
  EXPECT_EQ(frozen.f_loss_hat_N, later.f_loss_hat_N) << "observer must be frozen";
  EXPECT_EQ(frozen.f_th_N, later.f_th_N);
  EXPECT_TRUE(r.bridge.failsafe_bits() & kFailsafePilot);
  std::size_t setpoints = 0;
  for (std::size_t i = sent_before; i < r.recorder.sent.size(); ++i) {
    const Frame& f = r.recorder.sent[i].frame;
    setpoints += f.msgid == SetAttitudeTarget::kSpec.id ? 1 : 0;
    if (f.msgid == CommandLong::kSpec.id) {
      CommandLong c;
      decode(f, c);
      EXPECT_NE(c.command, kMavCmdDoSetMode) << "asked for OFFBOARD again: fighting the pilot";
    }
  }
  EXPECT_GT(setpoints, 350U) << "the stream must continue";
  EXPECT_EQ(r.vehicle.main_mode(), sitl::kPx4MainModePosctl);
  // The pilot hands back: the mission resumes.
  posctl.param2 = kPx4MainModeOffboard;
  r.inject_to_vehicle(posctl, 255, 190, kStrangerAddr);
  ASSERT_TRUE(
      r.run_until([&] { return r.find(BridgeEventKind::kOffboardRegained) != nullptr; }, 0.1));
  r.run_for(0.1);
  EXPECT_NE(r.bridge.controller().command().f_th_N, later.f_th_N);
}

TEST(OffboardBridge, PilotHoldingTheVehicleAtTheEndAbortsTheMission) {
  OffboardBridgeParams p = armed_params();
  p.duration_s = 4.0;
  Rig r(short_scenario(), p);
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(2.0);
  CommandLong posctl;
  posctl.command = kMavCmdDoSetMode;
  posctl.param1 = 1;
  posctl.param2 = sitl::kPx4MainModePosctl;
  posctl.target_system = 1;
  r.inject_to_vehicle(posctl, 255, 190, kStrangerAddr);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 3.0));
  EXPECT_EQ(r.find(BridgeEventKind::kLanding), nullptr) << "the pilot has it: fly does not land";
  expect_outcome(r.bridge, MissionStatus::kAborted,
                 "the pilot had the vehicle (not in OFFBOARD) from t = 2.0 s to the end of the "
                 "mission (4.0 s)",
                 1);
}

TEST(OffboardBridge, GeofenceBreachLands) {
  OffboardBridgeParams p = armed_params();
  p.geofence.min_W = Vec3(-0.5, -2, 0.2);  // the unit circle leaves it at x < -0.5
  p.geofence.max_W = Vec3(1.2, 2, 3);
  Rig r(short_scenario(), p);
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  ASSERT_TRUE(r.run_until([&] { return r.find(BridgeEventKind::kGeofence) != nullptr; }, 10.0));
  EXPECT_LT(r.find(BridgeEventKind::kGeofence)->t, 5.0);  // x = cos(0.5 t) < -0.5 after t = 4.2 s
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kLanding);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 10.0));
  EXPECT_TRUE(r.vehicle.touched_down());
  EXPECT_FALSE(r.vehicle.armed());
  expect_outcome(r.bridge, MissionStatus::kAborted, "outside the geofence at [-0.5", 1);
}

// The fault alarm is an event and the log's alarm column; a loss that leaves too little thrust
// above hover triggers the thrust-margin failsafe: fly lands, and the flight is aborted for it.
TEST(OffboardBridge, AFaultAlarmIsAnEventAndALostThrustMarginLands) {
  // A plant that can fall without the paper's lift pushing it down faster (sim::LiftLaw).
  experiment::Scenario s =
      short_scenario("vehicle: {lift: horizontal}\nobserver: {design: adaptive}\n");
  s.config.fault.type = fault::FaultType::kEffectiveness;
  s.config.fault.profile.magnitude = 0.5;  // margin 3.63 (1 - 0.5) - 1 = 0.82 < 1
  s.config.compensation.t_off_s = std::numeric_limits<Scalar>::infinity();
  Rig r(s, armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  ASSERT_TRUE(r.run_until([&] { return r.find(BridgeEventKind::kThrustMargin) != nullptr; }, 10.0));
  const BridgeEvent* detected = r.find(BridgeEventKind::kFaultDetected);
  ASSERT_NE(detected, nullptr);
  EXPECT_GT(detected->t, 5.0);  // the fault starts at 5 s
  EXPECT_LT(detected->t, 5.6);
  EXPECT_NE(detected->text.find("fault detected: the loss rose by"), std::string::npos);
  EXPECT_FALSE(is_failsafe(BridgeEventKind::kFaultDetected));
  EXPECT_TRUE(is_failsafe(BridgeEventKind::kThrustMargin));
  EXPECT_GT(r.find(BridgeEventKind::kThrustMargin)->t, detected->t);
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kLanding);
  EXPECT_NE(r.bridge.failsafe_bits() & kFailsafeThrustMargin, 0);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 15.0));
  EXPECT_TRUE(r.vehicle.touched_down());
  expect_outcome(r.bridge, MissionStatus::kAborted, "thrust margin", 1);
  const record::FlightLog& log = r.bridge.log();
  EXPECT_TRUE(log.monitored);
  EXPECT_EQ(log.alarm_detections, 1U);
  EXPECT_EQ(log.alarm_false_alarms, 0U);
  EXPECT_TRUE(std::isfinite(log.failsafe_time_s));
  EXPECT_STRNE(log.failsafe_reason, "");
  bool alarm_logged = false;
  for (const record::LogRow& row : log.rows) alarm_logged = alarm_logged || row.alarm == 1.0;
  EXPECT_TRUE(alarm_logged);
}

TEST(OffboardBridge, InterruptLandsAndFinishes) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(2.0);
  r.bridge.request_land("SIGINT");
  EXPECT_NE(r.find(BridgeEventKind::kInterrupt), nullptr);
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kLanding);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 10.0));
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kDone);
  EXPECT_NE(r.find(BridgeEventKind::kLanded), nullptr);
  EXPECT_TRUE(r.vehicle.touched_down());
  EXPECT_LT(std::abs(r.vehicle.simulator().velocity().z()), 2.0) << "a landing, not a fall";
  // Stopped by the user and landed: aborted, but fly exits 0.
  expect_outcome(r.bridge, MissionStatus::kAborted, "interrupted by the user (SIGINT) at t = 2.0 s",
                 0);
  EXPECT_TRUE(r.bridge.outcome().stopped_by_user);
}

// Hover calibration through the bridge: motors 20 % weaker than thrust.hover says (true hover
// thrust 0.3504, configured 0.2803), 5 s at trajectory(0) after arming, then the 20 s mission.
TEST(OffboardBridge, CalibratesTheHoverThrustBeforeTheMission) {
  const experiment::Scenario s = short_scenario(
      "vehicle: {motor_max_thrust: 5.6}\nthrust: {hover: 0.2803, calibrate_hover: 5}\n");
  Rig r(s, armed_params());
  EXPECT_EQ(r.bridge.calibration_seconds(), 5.0);
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  EXPECT_TRUE(r.bridge.calibrating());
  EXPECT_EQ(r.find(BridgeEventKind::kMissionStart), nullptr);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 45.0));
  ASSERT_TRUE(r.bridge.calibration().has_value());
  const control::HoverCalibrationResult& c = *r.bridge.calibration();
  const Scalar true_hover = 0.80 * 9.81 / (4 * 5.6);
  std::printf("bridge calibration: %.5f (true %.5f, %zu steps)\n", c.hover_thrust, true_hover,
              c.samples);
  EXPECT_TRUE(c.accepted);
  EXPECT_NEAR(c.hover_thrust, true_hover, 0.02 * true_hover);
  EXPECT_EQ(c.samples, 500u);
  EXPECT_DOUBLE_EQ(r.bridge.controller().normalizer().params().hover_thrust, c.hover_thrust);
  // The events: calibration started, accepted, then the mission at t = 0.
  const BridgeEvent* start = r.find(BridgeEventKind::kCalibration);
  const BridgeEvent* mission = r.find(BridgeEventKind::kMissionStart);
  ASSERT_NE(start, nullptr);
  ASSERT_NE(mission, nullptr);
  EXPECT_NEAR(start->t, -5.0, 1e-9);
  EXPECT_GE(mission->t, 0.0);
  EXPECT_LT(mission->t, 0.005);
  // 5 s of calibration, then the hold until the altitude settles (at most 5 s more).
  EXPECT_TRUE(c.settled);
  EXPECT_GT(c.settle_seconds, 0.45);
  EXPECT_LT(c.settle_seconds, 5.0);
  EXPECT_NEAR(mission->since_start_s - start->since_start_s, 5.0 + c.settle_seconds, 0.006);
  // The hover's and the settling's rows are logged at t < 0, and the metrics ignore them.
  std::size_t before = 0;
  for (const record::LogRow& row : r.bridge.log().rows) before += row.t < 0.0 ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(before), 200.0 * (5.0 + c.settle_seconds), 2.0);
  const experiment::Summary sum = experiment::summarize(s, r.bridge.log());
  EXPECT_EQ(sum.phases[0].samples, 1000u);  // [0, 5) s at 200 Hz
  EXPECT_LT(sum.phases[1].rms_ez, 0.05);    // the fault, compensated, on calibrated motors
  expect_outcome(r.bridge, MissionStatus::kCompleted, "", 0);
}

TEST(OffboardBridge, RefusedCalibrationLandsAndIsNotFlown) {
  // Default motors (true hover 0.2803) told 0.2: more than 30 % off.
  Rig r(short_scenario("thrust: {hover: 0.2, calibrate_hover: 5}\n"), armed_params());
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 30.0));
  ASSERT_TRUE(r.bridge.calibration().has_value());
  EXPECT_FALSE(r.bridge.calibration()->accepted);
  EXPECT_GT(r.bridge.calibration()->deviation, 0.3);
  EXPECT_EQ(r.find(BridgeEventKind::kMissionStart), nullptr);
  const BridgeEvent* landing = r.find(BridgeEventKind::kLanding);
  ASSERT_NE(landing, nullptr);
  EXPECT_NE(landing->text.find("hover calibration refused"), std::string::npos) << landing->text;
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kDone);
  EXPECT_TRUE(r.vehicle.touched_down());
  EXPECT_DOUBLE_EQ(r.bridge.controller().normalizer().params().hover_thrust, 0.2);  // unchanged
  // Nothing of the mission was flown: no row on the trajectory, no fault injected.
  for (std::size_t i = 0; i < r.bridge.log().rows.size(); ++i) {
    EXPECT_NE(r.bridge.log_extra()[i].phase == static_cast<std::uint8_t>(BridgePhase::kMission) &&
                  r.bridge.log().rows[i].t >= 0.0,
              true);
    EXPECT_EQ(r.bridge.log().rows[i].fault_active, 0.0);
  }
  expect_outcome(r.bridge, MissionStatus::kNotFlown,
                 "hover calibration refused: estimated hover thrust 0.2", 1);
}

TEST(OffboardBridge, InterruptDuringTheCalibrationLandsAndIsNotFlown) {
  Rig r(short_scenario("thrust: {calibrate_hover: 5}\n"), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(2.0);
  r.bridge.request_land("SIGINT");
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kLanding);
  EXPECT_FALSE(r.bridge.calibrating());
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 10.0));
  ASSERT_TRUE(r.bridge.calibration().has_value());
  EXPECT_EQ(r.bridge.calibration()->refusal, control::HoverRefusal::kInterrupted);
  EXPECT_EQ(r.find(BridgeEventKind::kMissionStart), nullptr);
  expect_outcome(r.bridge, MissionStatus::kNotFlown,
                 "during the hover calibration: interrupted by the user (SIGINT) at t = -3.0 s", 1);
}

TEST(OffboardBridge, StateLostDuringTheTouchdownRampDoesNotHoverAgain) {
  OffboardBridgeParams p = armed_params();
  p.duration_s = 2.0;
  Rig r(short_scenario(), p);
  auto ramping = [&] {
    for (const BridgeEvent& e : r.bridge.events()) {
      if (e.text == "touchdown: thrust ramp to 0") return true;
    }
    return false;
  };
  ASSERT_TRUE(r.run_until(ramping, 15.0));
  r.vehicle_end.mute = true;  // the vehicle goes silent on the ground: no state, no disarm seen
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 1.1));
  EXPECT_EQ(r.find(BridgeEventKind::kStateTimeout), nullptr);
  EXPECT_EQ(r.find(BridgeEventKind::kBlindLand), nullptr);
  EXPECT_EQ(r.bridge.last_setpoint().thrust, 0.0F);
  expect_outcome(r.bridge, MissionStatus::kCompleted, "", 0);
}

TEST(OffboardBridge, DisarmedAndOutOfOffboardWhileLandingIsLandedNotAPilot) {
  // The touchdown heartbeat is lost; the next one already shows the vehicle reset for the next
  // flight (POSCTL, disarmed): that is a landed vehicle, not a pilot to wait for.
  OffboardBridgeParams p = armed_params();
  p.duration_s = 2.0;
  Rig r(short_scenario(), p);
  ASSERT_TRUE(r.run_until([&] { return r.find(BridgeEventKind::kLanding) != nullptr; }, 10.0));
  r.run_for(0.5);
  r.vehicle_end.mute = true;
  Heartbeat hb = r.vehicle.heartbeat();
  hb.base_mode = kMavModeFlagCustomModeEnabled;  // disarmed
  hb.custom_mode = static_cast<std::uint32_t>(sitl::kPx4MainModePosctl) << 16;
  r.inject_to_bridge(hb, 1, 1, kVehicleAddr);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 0.02));
  EXPECT_EQ(r.find(BridgeEventKind::kOffboardLost), nullptr);
  ASSERT_NE(r.find(BridgeEventKind::kLanded), nullptr);
  EXPECT_EQ(r.find(BridgeEventKind::kLanded)->text, "vehicle disarmed: landed");
  EXPECT_EQ(r.bridge.last_setpoint().thrust, 0.0F);
  expect_outcome(r.bridge, MissionStatus::kCompleted, "", 0);
}

TEST(OffboardBridge, SecondSignalStopsAtOnceWithoutLanding) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(2.0);
  r.bridge.request_land("SIGINT");
  r.run_for(0.2);
  r.bridge.stop_now("SIGINT");
  EXPECT_TRUE(r.bridge.outcome().stopped_at_once);
  // The first cause stays the failure, then what the stop left undone; the exit status says fly did
  // not land the vehicle.
  expect_outcome(r.bridge, MissionStatus::kAborted,
                 "interrupted by the user (SIGINT) at t = 2.0 s of 20.0 s; then stopped at once by "
                 "a second SIGINT at t = 2.2 s, not landed by fly",
                 1);
  Rig q(short_scenario(), armed_params());
  ASSERT_TRUE(q.run_until([&] { return in_mission(q); }, 5.0));
  q.run_for(1.0);
  q.bridge.stop_now("SIGTERM");
  expect_outcome(q.bridge, MissionStatus::kAborted,
                 "stopped at once by a second SIGTERM at t = 1.0 s, not landed by fly", 1);
  // After a completed mission, during the landing: still completed, but not landed by fly.
  OffboardBridgeParams p = armed_params();
  p.duration_s = 1.0;
  Rig c(short_scenario(), p);
  ASSERT_TRUE(c.run_until([&] { return c.bridge.phase() == BridgePhase::kLanding; }, 5.0));
  c.run_for(0.3);
  c.bridge.stop_now("SIGINT");
  expect_outcome(c.bridge, MissionStatus::kCompleted, "", 1);
  EXPECT_EQ(c.bridge.outcome().stop_note,
            "stopped at once by a second SIGINT at t = 1.3 s, not landed by fly");
}

TEST(OffboardBridge, VehicleDisarmedDuringTheMissionEndsIt) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(3.0);
  CommandLong kill;  // the pilot's kill switch: a forced disarm in the air
  kill.command = kMavCmdComponentArmDisarm;
  kill.param1 = 0;
  kill.param2 = 21196;
  kill.target_system = 1;
  r.inject_to_vehicle(kill, 255, 190, kStrangerAddr);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 0.1));
  EXPECT_NE(r.find(BridgeEventKind::kVehicleDisarmed), nullptr);
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kDone);
  expect_outcome(r.bridge, MissionStatus::kAborted, "vehicle disarmed at t = 3.0 s of 20.0 s", 1);
}

TEST(OffboardBridge, AcceptsOnlyItsVehicle) {
  Rig r(short_scenario(), armed_params());
  // Before its first HEARTBEAT nobody is the vehicle: an impostor's heartbeat with another sysid
  // does not lock the address.
  Heartbeat hb = r.vehicle.heartbeat();
  r.inject_to_bridge(hb, 42, 1, kStrangerAddr);
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  EXPECT_EQ(r.bridge.vehicle_address(), kVehicleAddr);
  r.run_for(1.0);
  const BridgeLinkStats before = r.bridge.link_stats();
  const Vec3 x_before = r.vehicle.position();
  VehicleState far;
  far.x_W = Vec3(50, 50, 50);
  r.inject_to_bridge(odometry_from_state(far, 0, 0), 1, 1,
                     kStrangerAddr);  // right ids, wrong address
  r.inject_to_bridge(odometry_from_state(far, 0, 0), 7, 1,
                     kVehicleAddr);  // right address, wrong sysid
  r.inject_to_bridge(odometry_from_state(far, 0, 0), 1, 200, kVehicleAddr);  // wrong compid
  std::array<std::uint8_t, 40> junk{};
  for (std::size_t i = 0; i < junk.size(); ++i)
    junk[i] = static_cast<std::uint8_t>(0xFD ^ (i * 37));
  r.bridge_end.inject(junk, kVehicleAddr);
  std::array<std::uint8_t, kMaxFrameLength> buf{};
  std::size_t n = encode_frame(odometry_from_state(far, 0, 0), {0, 1, 1}, buf);
  buf[n - 1] ^= 0x55;  // bad CRC
  r.bridge_end.inject(std::span<const std::uint8_t>(buf.data(), n), kVehicleAddr);
  r.run_for(0.05);
  const BridgeLinkStats after = r.bridge.link_stats();
  EXPECT_EQ(after.foreign_address, before.foreign_address + 1);
  EXPECT_EQ(after.foreign_system, before.foreign_system + 2);
  EXPECT_GE(after.malformed, before.malformed + 1);           // the bad CRC
  EXPECT_GE(after.garbage_bytes, before.garbage_bytes + 30);  // the junk
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kMission);
  EXPECT_LT(std::abs(r.bridge.log().rows.back().x - x_before.x()), 0.5) << "a foreign state got in";
  EXPECT_EQ(r.find(BridgeEventKind::kGeofence), nullptr);
}

SigningConfig signing_key(std::uint8_t fill) {
  SigningConfig c;
  c.key.fill(fill);
  return c;
}

TEST(OffboardBridge, SignedLinkFliesAsTheUnsignedOneAndRejectsNothing) {
  const experiment::Scenario s = short_scenario();
  OffboardBridgeParams bp = armed_params();
  bp.signing = signing_key(0x11);
  sitl::SitlParams sp = testing::with_pilot_gcs();
  sp.signing = signing_key(0x11);
  Rig signed_rig(s, bp, sp);
  ASSERT_TRUE(signed_rig.run_until([&] { return signed_rig.bridge.finished(); }, 40.0));
  expect_outcome(signed_rig.bridge, MissionStatus::kCompleted, "", 0);
  Rig plain(s, armed_params());
  ASSERT_TRUE(plain.run_until([&] { return plain.bridge.finished(); }, 40.0));
  const BridgeLinkStats l = signed_rig.bridge.link_stats();
  const sitl::SitlLinkStats v = signed_rig.vehicle.link_stats();
  EXPECT_EQ(l.unsigned_frames + l.bad_signature + l.replayed + l.malformed, 0u);
  EXPECT_EQ(v.unsigned_frames + v.bad_signature + v.replayed + v.malformed, 0u);
  EXPECT_GT(l.states, 2500u);
  EXPECT_EQ(l.states, plain.bridge.link_stats().states);
  const experiment::Summary a = experiment::summarize(s, signed_rig.bridge.log());
  const experiment::Summary b = experiment::summarize(s, plain.bridge.log());
  // Signing changes no byte the controller sees: the same flight.
  EXPECT_DOUBLE_EQ(a.phases[1].rms_ez, b.phases[1].rms_ez);
}

TEST(OffboardBridge, WithAKeyOnlyFramesSignedWithItMakeAVehicle) {
  OffboardBridgeParams bp = armed_params();
  bp.signing = signing_key(0x22);
  sitl::SitlParams sp = testing::with_pilot_gcs();
  sp.signing = signing_key(0x33);  // another key: the two never hear each other
  Rig r(short_scenario(), bp, sp);
  r.run_for(3.0);
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kConnecting);
  EXPECT_FALSE(r.vehicle.has_client());
  const sitl::SitlLinkStats v = r.vehicle.link_stats();
  EXPECT_GE(v.bad_signature, 3u);  // fly's HEARTBEATs, 1 Hz
  EXPECT_EQ(v.clients, 0u);
  // (The in-memory pipe delivers what the vehicle sends even without a client: under the other
  // key, all of it is a bad signature to the bridge.)
  const BridgeLinkStats l0 = r.bridge.link_stats();
  EXPECT_GT(l0.bad_signature, 300u);
  EXPECT_EQ(l0.frames + l0.states + l0.unsigned_frames + l0.replayed, 0u);
  r.vehicle_end.mute = true;

  // Unsigned, and signed with the vehicle's key: the bridge counts them by kind, takes none.
  Sender plain(1, 1);
  Sender wrong(1, 1);
  wrong.enable_signing(signing_key(0x33));
  VehicleState x;
  for (Sender* snd : {&plain, &wrong}) {
    r.bridge_end.inject(snd->pack(r.vehicle.heartbeat()), kVehicleAddr);
    r.bridge_end.inject(snd->pack(odometry_from_state(x, 0, 0)), kVehicleAddr);
  }
  r.run_for(0.1);
  const BridgeLinkStats l = r.bridge.link_stats();
  EXPECT_EQ(l.unsigned_frames, 2u);
  EXPECT_EQ(l.bad_signature, l0.bad_signature + 2);
  EXPECT_EQ(l.frames + l.states + l.before_vehicle, 0u);
  // The same frame signed with the bridge's key is a vehicle; sent again, a replay.
  Sender right(1, 1);
  right.enable_signing(signing_key(0x22));
  const auto hb = right.pack(r.vehicle.heartbeat());
  const std::vector<std::uint8_t> copy(hb.begin(), hb.end());
  r.bridge_end.inject(copy, kVehicleAddr);
  r.bridge_end.inject(copy, kVehicleAddr);
  r.run_for(0.1);
  EXPECT_EQ(r.bridge.link_stats().frames, 1u);
  EXPECT_EQ(r.bridge.link_stats().replayed, 1u);
  EXPECT_EQ(r.bridge.vehicle_address(), kVehicleAddr);
}

TEST(OffboardBridge, SignedVehicleIgnoresUnsignedClientsAndCommands) {
  sitl::SitlParams sp = testing::with_pilot_gcs();
  sp.signing = signing_key(0x44);
  Rig r(short_scenario(), armed_params(), sp);  // the bridge does not sign
  r.run_for(3.0);
  EXPECT_FALSE(r.vehicle.has_client());
  CommandLong arm;
  arm.command = kMavCmdComponentArmDisarm;
  arm.param1 = 1;
  arm.target_system = 1;
  arm.target_component = 1;
  r.inject_to_vehicle(arm, 255, 190, kStrangerAddr);  // the named ground station, unsigned
  r.run_for(0.1);
  EXPECT_FALSE(r.vehicle.armed());
  const sitl::SitlLinkStats v = r.vehicle.link_stats();
  EXPECT_GE(v.unsigned_frames, 4u);  // the bridge's HEARTBEATs (1 Hz, 3 s) and the arm
  EXPECT_EQ(v.clients + v.gcs_commands, 0u);
  EXPECT_EQ(r.bridge.phase(), BridgePhase::kConnecting);
}

TEST(OffboardBridge, EmptyAndOversizeDatagramsAreCountedAndTheRestIsStillRead) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(1.0);
  // Park the vehicle's own traffic behind 200 empty datagrams (some from the vehicle's address)
  // and an oversize one: a reader that stopped at an empty datagram would see no state this
  // period.
  r.run_for(0.004);  // just before a bridge period
  const BridgeLinkStats before = r.bridge.link_stats();
  const std::uint64_t states_before = before.states;
  for (int i = 0; i < 200; ++i)
    r.bridge_end.inject(std::span<const std::uint8_t>(), i % 2 ? kVehicleAddr : kStrangerAddr);
  std::vector<std::uint8_t> big(4000, 0xFD);
  r.bridge_end.inject(big, kVehicleAddr);
  VehicleState s;
  s.x_W = r.vehicle.position();
  r.inject_to_bridge(odometry_from_state(s, 0, 0), 1, 1, kVehicleAddr);
  r.run_for(0.001);  // one bridge step
  const BridgeLinkStats after = r.bridge.link_stats();
  EXPECT_EQ(after.empty, before.empty + 200);
  EXPECT_EQ(after.oversize, before.oversize + 1);
  EXPECT_TRUE(r.bridge_end.inbox().empty()) << "the reading stopped at an empty datagram";
  EXPECT_GE(after.states, states_before + 1);
  EXPECT_EQ(after.drain_limited, before.drain_limited);
  // More than a period can read: the rest waits for the next period, counted.
  for (int i = 0; i < kMaxDatagramsPerStep + 10; ++i)
    r.bridge_end.inject(std::span<const std::uint8_t>(), kStrangerAddr);
  r.run_for(0.005);
  EXPECT_EQ(r.bridge.link_stats().drain_limited, after.drain_limited + 1);
  r.run_for(0.005);
  EXPECT_EQ(r.bridge.link_stats().empty, after.empty + kMaxDatagramsPerStep + 10);
  EXPECT_EQ(r.bridge.failsafe_bits(), 0);
}

TEST(OffboardBridge, HardTouchdownIsACrashWhateverElseHappened) {
  sitl::SitlParams sp = testing::with_pilot_gcs();
  sp.uniform_motor_loss = 0.6;  // the vehicle cannot hold itself up
  sp.uniform_motor_loss_start_s = 3.0;
  sp.serve_next_flight = false;
  Rig r(short_scenario(), armed_params(), sp);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 15.0));
  const BridgeOutcome o = r.bridge.outcome();
  ASSERT_NE(r.find(BridgeEventKind::kHardTouchdown), nullptr);
  EXPECT_TRUE(is_failsafe(BridgeEventKind::kHardTouchdown));
  expect_outcome(r.bridge, MissionStatus::kCrashed, "hard touchdown at t = ", 1);
  EXPECT_TRUE(o.ground_contact);
  EXPECT_LT(o.touchdown_vz_mps, -r.bridge.params().hard_touchdown_mps);
  EXPECT_LE(o.touchdown_z_m, kGroundContactHeightM);
  EXPECT_GT(o.touchdown_t_s, 3.0);
  EXPECT_TRUE(r.vehicle.touched_down());
}

TEST(OffboardBridge, AGentleLandingIsNoCrashAndRecordsItsTouchdown) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 40.0));
  const BridgeOutcome o = r.bridge.outcome();
  expect_outcome(r.bridge, MissionStatus::kCompleted, "", 0);
  EXPECT_TRUE(o.ground_contact);
  EXPECT_LT(o.touchdown_vz_mps, -0.1);  // it was descending
  EXPECT_GT(o.touchdown_vz_mps, -r.bridge.params().hard_touchdown_mps);
  EXPECT_EQ(r.find(BridgeEventKind::kHardTouchdown), nullptr);
}

TEST(OffboardBridge, HardTouchdownLimitMustExceedTheLandingSpeed) {
  OffboardBridgeParams p;
  p.land_speed_mps = 1.0;
  p.hard_touchdown_mps = 1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.hard_touchdown_mps = 1.5;
  EXPECT_NO_THROW(p.validate());
}

TEST(OffboardBridge, EverySetpointOnTheWireIsWithinLimits) {
  experiment::Scenario s = short_scenario();
  Rig r(s, armed_params());
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 40.0));
  const auto& pc = s.config.controller.controller;
  std::size_t n = 0;
  for (const auto& sent : r.recorder.sent) {
    if (sent.frame.msgid != SetAttitudeTarget::kSpec.id) continue;
    SetAttitudeTarget m;
    decode(sent.frame, m);
    ++n;
    EXPECT_EQ(m.type_mask, kAttitudeTargetIgnoreAttitude);
    EXPECT_EQ(m.target_system, 1);
    EXPECT_EQ(m.target_component, 1);
    ASSERT_TRUE(std::isfinite(m.thrust));
    EXPECT_GE(m.thrust, 0.0F);
    EXPECT_LE(m.thrust, 1.0F);
    for (float w : {m.body_roll_rate, m.body_pitch_rate, m.body_yaw_rate}) {
      ASSERT_TRUE(std::isfinite(w));
      EXPECT_LE(std::abs(w), pc.max_body_rate + 1e-6);
    }
  }
  EXPECT_GT(n, 4000U);
  for (const record::LogRow& row : r.bridge.log().rows) {
    const Scalar tilt_d = std::acos(std::cos(row.phi_d) * std::cos(row.theta_d));
    EXPECT_LE(tilt_d, pc.max_tilt_rad + 1e-9);
  }
  EXPECT_TRUE(r.vehicle.touched_down());
}

// The bridge and the MAVLink vehicle in lock-step (no network, no scheduling noise) fly the
// shortened abrupt-additive flight about as well as the in-process closed loop.
TEST(OffboardBridge, LockStepFlightMatchesTheInProcessRun) {
  const experiment::Scenario s = short_scenario();
  Rig r(s, armed_params());
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 40.0));
  const experiment::Summary fly = experiment::summarize(s, r.bridge.log());
  const experiment::RunResult run = experiment::run_scenario(s);
  ASSERT_EQ(fly.phases.size(), 4U);
  const Scalar ratio = fly.phases[1].rms_ez / run.summary.phases[1].rms_ez;
  RecordProperty("rms_ratio_fault_comp_on", std::to_string(ratio));
  std::printf("lock-step: rms_ez 5-12 s fly %.4f, run %.4f, ratio %.2f\n", fly.phases[1].rms_ez,
              run.summary.phases[1].rms_ez, ratio);
  EXPECT_LT(ratio, 1.5);
  EXPECT_GT(fly.phases[2].rms_ez, 3 * fly.phases[1].rms_ez);  // compensation off: visibly worse
  EXPECT_EQ(r.bridge.events().front().kind, BridgeEventKind::kVehicleFound);
  expect_outcome(r.bridge, MissionStatus::kCompleted, "", 0);
}

TEST(OffboardBridge, TwoFlightsInARowAgainstOneVehicle) {
  // The first flight lands; the vehicle, once its client is silent, is reset to the start and a
  // second bridge (a new `fly`) flies the same mission, as well as the first.
  const experiment::Scenario s = short_scenario();
  Rig r(s, armed_params());
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 40.0));
  expect_outcome(r.bridge, MissionStatus::kCompleted, "", 0);
  r.bridge_alive = false;  // this `fly` has exited
  r.run_for(1.5);
  ASSERT_EQ(r.vehicle.flights_ended(), 1);
  EXPECT_FALSE(r.vehicle.touched_down());
  r.bridge_end.inbox().clear();  // a new process: a new socket
  OffboardBridge second(mission_of(s), armed_params(), r.bridge_end, r.clock);
  for (long k = 0; k < 40'000 && !second.finished(); ++k) {
    r.clock.advance(1'000'000);
    ++r.ms;
    r.vehicle.step();
    if (r.ms % r.period_ms == 0) second.step();
  }
  ASSERT_TRUE(second.finished());
  expect_outcome(second, MissionStatus::kCompleted, "", 0);
  const experiment::Summary a = experiment::summarize(s, r.bridge.log());
  const experiment::Summary b = experiment::summarize(s, second.log());
  std::printf("two flights: rms_ez 5-12 s %.4f m then %.4f m\n", a.phases[1].rms_ez,
              b.phases[1].rms_ez);
  EXPECT_NEAR(b.phases[1].rms_ez, a.phases[1].rms_ez, 0.2 * a.phases[1].rms_ez);
}

TEST(OffboardBridge, TimesyncGivesEachStateItsAgeFromTheVehiclesClock) {
  // The vehicle boots 1 s after our clock's zero and its clock runs 200 ppm fast.
  sitl::SitlParams vp = testing::with_pilot_gcs();
  vp.clock_drift_ppm = 200.0;
  Rig r(short_scenario(), armed_params(), vp);
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(4.0);
  const BridgeTimeStats t = r.bridge.time_stats();
  EXPECT_EQ(t.time_source, TimeSource::kTimesync);
  EXPECT_TRUE(t.synced);
  EXPECT_TRUE(t.predict);
  EXPECT_GT(t.predicted_steps, 700u);
  // In memory the bridge reads its datagrams only at its 5 ms steps: the round trip is the wait
  // for the step, and half of it shifts the offset.
  EXPECT_LT(t.rtt_s, 0.0055);
  // Ours minus the vehicle's, now: it booted at our 1 s and has run 200 ppm fast since.
  EXPECT_NEAR(t.clock_offset_s, 1.0 - 200e-6 * (r.now_s() - 1.0), 0.003);
  // A state is the mocap sample of 10 ms before it was sent, read at the next 5 ms step.
  EXPECT_GT(t.arrival_age_p50_s, 0.009);
  EXPECT_LT(t.arrival_age_p50_s, 0.016);
  EXPECT_GE(t.use_age_p50_s, t.arrival_age_p50_s);
  EXPECT_LT(t.use_age_max_s, 0.035);
  EXPECT_EQ(t.reordered_states + t.duplicate_states + t.future_stamps, 0u);
  // The vehicle asked too, and we answered: it knows our clock.
  EXPECT_GT(r.vehicle.timesync().stats().answers, 40u);
  EXPECT_TRUE(r.vehicle.timesync().synced());
  EXPECT_GT(t.timesync.requests_answered, 40u);
  ASSERT_TRUE(r.run_until([&] { return r.bridge.finished(); }, 40.0));
  EXPECT_EQ(r.bridge.outcome().status, MissionStatus::kCompleted);
}

TEST(OffboardBridge, WithoutTimesyncAnswersTheAgeComesFromArrivalAndNothingIsPredicted) {
  sitl::SitlParams vp = testing::with_pilot_gcs();
  vp.timesync = false;
  Rig r(short_scenario(), armed_params(), vp);
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(2.0);
  const BridgeTimeStats t = r.bridge.time_stats();
  EXPECT_EQ(t.time_source, TimeSource::kArrival);
  EXPECT_FALSE(t.predict);
  EXPECT_EQ(t.predicted_steps, 0u);
  EXPECT_GT(t.timesync.requests_sent, 10u);
  EXPECT_EQ(t.timesync.answers, 0u);
  bool said = false;
  for (const BridgeEvent& e : r.bridge.events()) {
    said = said || e.text.find("did not answer TIMESYNC") != std::string::npos;
  }
  EXPECT_TRUE(said);
  // Arrival ages: only how long a state is held between two mocap samples (120 Hz, 5 ms steps).
  EXPECT_LT(t.use_age_max_s, 0.0155);
}

TEST(OffboardBridge, AnOvertakenOrRepeatedStateIsDropped) {
  Rig r(short_scenario(), armed_params());
  ASSERT_TRUE(r.run_until([&] { return in_mission(r); }, 5.0));
  r.run_for(1.0);
  const std::uint64_t states = r.bridge.link_stats().states;
  VehicleState far;
  far.x_W = Vec3(3, 3, 3);
  // Stamped 50 ms before the latest state: overtaken on the link. 2 s before: the vehicle's clock
  // started again, taken.
  const auto now_us = static_cast<std::uint64_t>(r.vehicle.boot_ns(r.clock.now_ns()) / 1000);
  r.inject_to_bridge(odometry_from_state(far, now_us - 60'000, 0), 1, 1, kVehicleAddr);
  r.run_for(0.005);
  const BridgeTimeStats t = r.bridge.time_stats();
  EXPECT_EQ(t.reordered_states, 1u);
  EXPECT_LT(std::abs(r.bridge.log().rows.back().x), 1.5) << "the overtaken state was used";
  // The same stamp twice: a duplicate.
  const auto dup_us = static_cast<std::uint64_t>(r.vehicle.boot_ns(r.clock.now_ns()) / 1000);
  r.inject_to_bridge(odometry_from_state(far, dup_us, 0), 1, 1, kVehicleAddr);
  r.inject_to_bridge(odometry_from_state(far, dup_us, 0), 1, 1, kVehicleAddr);
  r.run_for(0.005);
  EXPECT_EQ(r.bridge.time_stats().duplicate_states, t.duplicate_states + 1);
  r.run_for(0.05);
  EXPECT_GT(r.bridge.link_stats().states, states + 2);  // the vehicle's own states go on
}

}  // namespace
}  // namespace supertwist::bridge

namespace supertwist::bridge {
namespace {

using namespace mavlink;  // the MAVLink vocabulary: messages, codec, PacketIo, Clock

/// A vehicle reduced to fixed buffers, so that nothing but the bridge can allocate: it answers
/// every command with an accepted ACK, and each poll round delivers one HEARTBEAT (OFFBOARD, armed)
/// and one ODOMETRY at the start point.
class ScriptedVehicleIo final : public PacketIo {
 public:
  explicit ScriptedVehicleIo(bool local_position = false) : local_position_(local_position) {
    Heartbeat hb;
    hb.type = kMavTypeQuadrotor;
    hb.autopilot = kMavAutopilotPx4;
    hb.base_mode = kMavModeFlagCustomModeEnabled | kMavModeFlagSafetyArmed;
    hb.custom_mode = static_cast<std::uint32_t>(kPx4MainModeOffboard) << 16;
    hb_len_ = encode_frame(hb, {0, 1, 1}, hb_);
    VehicleState s;
    s.x_W = Vec3(1.0, 0.0, 1.5);
    odom_len_ = encode_frame(odometry_from_state(s, 0, 0), {0, 1, 1}, odom_);
    if (local_position_) {  // ATTITUDE_QUATERNION first (in the HEARTBEAT slot's place), then the
                            // position
      hb_len_ += encode_frame(attitude_from_state(s, 0), {0, 1, 1},
                              std::span<std::uint8_t>(hb_.data() + hb_len_, hb_.size() - hb_len_));
      odom_len_ = encode_frame(local_position_from_state(s, 0), {0, 1, 1}, odom_);
    }
  }
  bool send(std::span<const std::uint8_t> d) noexcept override {
    parser_.feed(d, [&](const Frame& f) {
      CommandLong c;
      if (decode(f, c)) {
        CommandAck a;
        a.command = c.command;
        ack_len_ = encode_frame(a, {0, 1, 1}, ack_);
      }
    });
    return true;
  }
  // One round per bridge step: HEARTBEAT, ODOMETRY, the pending ACK if any, then nothing.
  UdpReceive poll(std::span<std::uint8_t> b) noexcept override {
    UdpReceive r;
    r.from = testing::kVehicleAddr;
    const std::uint8_t* src = nullptr;
    switch (next_++) {
      case 0:
        src = hb_.data(), r.size = hb_len_;
        break;
      case 1:
        src = odom_.data(), r.size = odom_len_;
        break;
      case 2:
        if (ack_len_ > 0) {
          src = ack_.data(), r.size = ack_len_, ack_len_ = 0;
          break;
        }
        [[fallthrough]];
      default:
        next_ = 0;
        return r;
    }
    std::copy_n(src, r.size, b.begin());
    r.received = true;
    return r;
  }

 private:
  bool local_position_;
  std::array<std::uint8_t, 2 * kMaxFrameLength> hb_{};
  std::array<std::uint8_t, kMaxFrameLength> odom_{}, ack_{};
  std::size_t hb_len_ = 0, odom_len_ = 0, ack_len_ = 0;
  int next_ = 0;
  Parser parser_;
};

TEST(OffboardBridge, MissionStepAllocatesNothing) {
  ScriptedVehicleIo io;
  ManualClock clock;
  OffboardBridgeParams p;
  p.arm = true;
  OffboardBridge bridge(mission_of(testing::short_scenario()), p, io, clock);
  for (int k = 0; k < 2000 && bridge.phase() != BridgePhase::kMission; ++k) {
    clock.advance(bridge.period_ns());
    bridge.step();
  }
  ASSERT_EQ(bridge.phase(), BridgePhase::kMission);
  for (int k = 0; k < 100; ++k) {  // past the first steps
    clock.advance(bridge.period_ns());
    bridge.step();
  }
  const std::size_t events = bridge.events().size();
  const std::size_t rows = bridge.log().rows.size();
  test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {  // 5 s into the fault window: controller, injection, log, send
    clock.advance(bridge.period_ns());
    bridge.step();
  }
  EXPECT_EQ(counter.count(), 0U);
  EXPECT_EQ(bridge.events().size(), events) << "no event expected in steady flight";
  EXPECT_EQ(bridge.log().rows.size(), rows + 1000);
}

// A real vehicle's mass is unknown: the additive fault f_loss = M a is sized with the mass the
// controller's model believes, whatever the scenario says of a simulated plant.
TEST(OffboardBridge, AdditiveFaultIsSizedWithTheModelsMass) {
  const experiment::Scenario s = testing::short_scenario("vehicle: {mass: 0.85}\n");
  Mission m = mission_of(s);
  ASSERT_EQ(m.fault.type, fault::FaultType::kAdditive);
  m.controller.model.mass_kg = 0.7;
  ScriptedVehicleIo io;
  ManualClock clock;
  OffboardBridgeParams p;
  p.arm = true;
  OffboardBridge bridge(m, p, io, clock);
  for (int k = 0; k < 4000 && (bridge.log().rows.empty() || bridge.log().rows.back().t < 6.0);
       ++k) {
    clock.advance(bridge.period_ns());
    bridge.step();
  }
  ASSERT_FALSE(bridge.log().rows.empty());
  const record::LogRow& row = bridge.log().rows.back();
  ASSERT_GE(row.t, 6.0);  // in the fault window, 5-16 s, magnitude 1.0 m/s^2
  EXPECT_EQ(row.fault_active, 1.0);
  EXPECT_DOUBLE_EQ(row.f_loss, 0.7 * 1.0);
  EXPECT_DOUBLE_EQ(m.fault_mass_kg(), 0.7);
}

TEST(OffboardBridge, FliesOnLocalPositionAndAttitudeWithoutOdometry) {
  ScriptedVehicleIo io(/*local_position=*/true);
  ManualClock clock;
  OffboardBridgeParams p;
  p.arm = true;
  OffboardBridge bridge(mission_of(testing::short_scenario()), p, io, clock);
  for (int k = 0; k < 2000 && bridge.phase() != BridgePhase::kMission; ++k) {
    clock.advance(bridge.period_ns());
    bridge.step();
  }
  ASSERT_EQ(bridge.phase(), BridgePhase::kMission);
  for (int k = 0; k < 200; ++k) {
    clock.advance(bridge.period_ns());
    bridge.step();
  }
  EXPECT_GT(bridge.link_stats().states, 400U);
  EXPECT_EQ(bridge.link_stats().rejected_states, 0U);
  EXPECT_DOUBLE_EQ(bridge.log().rows.back().x, 1.0);
  EXPECT_DOUBLE_EQ(bridge.log().rows.back().z, 1.5);
  EXPECT_EQ(bridge.failsafe_bits(), 0);
}

}  // namespace
}  // namespace supertwist::bridge
