// The PX4 offboard bridge behind `supertwist fly`: a state machine that brings a PX4 vehicle into
// OFFBOARD body-rate (or attitude) mode, flies a Mission (mission.hpp: trajectory + fault schedule
// injected at the command) with the outer-loop controller at the mission's controller rate, and
// runs the failsafes. It knows nothing of the simulator or of scenarios: the vehicle is whatever
// answers. It owns no socket and no clock: it reads and writes datagrams through PacketIo and reads
// time from Clock (mavlink/link_io.hpp), so tests drive it with in-memory queues and a manual
// clock, and run_offboard_realtime() (offboard_runtime.hpp) drives it on UDP at absolute deadlines.
//
// One step() = one controller period, in this order:
//   1. receive: drain every waiting datagram (at most kMaxDatagramsPerStep; an empty or junk
//      datagram is counted and the draining goes on, the rest waits for the next period): only the
//      configured vehicle is heard (its UDP address, locked at its first valid HEARTBEAT, and its
//      sysid/compid); the rest is counted by kind (BridgeLinkStats) and dropped; ODOMETRY (or
//      LOCAL_POSITION_NED + ATTITUDE_QUATERNION) -> state in ENU/FLU, converted once by
//      vehicle_state.hpp; HEARTBEAT -> mode and armed state; COMMAND_ACK -> pending command;
//   2. before the mission, the start-up sequence; during and after it, the failsafe policy decides
//      the phase (below);
//   3. the mission step: the reference (trajectory, hover or landing), the controller (stepped
//      only on a fresh state, in OFFBOARD) and the mission's fault injected at the command
//      (fault::inject_command_fault, as in the paper and in `run`'s closed loop; the additive fault
//      sized with the model's mass, mission.hpp), or the open-loop blind-land thrust;
//   4. the setpoint stream: one SET_ATTITUDE_TARGET (type_mask 128, FRD rates, thrust in [0, 1];
//      with mission.attitude_setpoints the attitude form, type_mask 3: the quaternion of the
//      controller's Phi_d, the reference's yaw rate as PX4's yaw feed-forward, the thrust; where
//      the rate form would send zero rates -- hover on stale state, blind land, the touchdown
//      ramp, start-up -- a level attitude at the yaw held), checked finite and clamped, and a log
//      row;
//   5. a HEARTBEAT every heartbeat_period_s.
//
// Time (docs/design.md "State age"): every state the vehicle sends is already old when it
// arrives (its estimator, the link), and the command computed from it acts later still.
//   TIMESYNC (mavlink/time_sync.hpp): requests at 10 Hz once the vehicle is found, the vehicle's
//     requests answered; at the end of the warm-up the time source is chosen for the flight:
//     timesync when the offset is usable, otherwise arrival (event; also with params.timesync
//     off). Arrival times come from the kernel's receive timestamp where the PacketIo has one.
//   The state's instant: ODOMETRY.time_usec (LOCAL_POSITION_NED.time_boot_ms) mapped to our
//     clock with the offset; its age at any moment is now minus that instant (with arrival: now
//     minus its arrival). A state stamped with the previous one's time, or up to 1 s older
//     (overtaken on the link), is dropped (more than 1 s older: the vehicle's clock started again,
//     taken); one stamped after it arrived gets its arrival time. Arrival times (UdpReceive::rx_ns)
//     are CLOCK_MONOTONIC, the clock fly runs on (mavlink::MonotonicClock).
//   The stale-state failsafe compares that age with state_timeout_s.
//   Prediction (params.predict, with time from TIMESYNC, control/state_predictor.hpp): in the
//     mission and the controlled landing, the controller runs on the state carried forward from its
//     instant to now + d, d = rtt / 2 the one-way delay of the command (at most state_timeout_s),
//     with the commands sent over that interval (CommandHistory: thrust in newtons before the
//     mission's fault, body rates or attitudes) and the observer's loss estimate f̂; it tracks the
//     trajectory at t + d, the instant its command takes effect. The observer is driven at the
//     sample's instant instead, with the thrust that acted then (the command sent d before it),
//     so that its model and its measurement belong together whatever the delay; it then lags by
//     the age, which no prediction can remove, and is not fed its own extrapolation back (a loop
//     that delays it further). The log pairs each state with the reference at its instant.
//
// Start-up (PX4's rules, docs/design.md "PX4 over MAVLink"): wait for the vehicle's HEARTBEAT and a
// state; stream setpoints (the controller's hover command: thrust M g normalised, zero rates, or a
// level attitude) for setpoint_warmup_s (> 1 s); check the vehicle is within max_start_distance_m
// of trajectory(0); COMMAND_LONG DO_SET_MODE (param1 1, param2 6), repeated every command_retry_s
// until COMMAND_ACK accepted AND the HEARTBEAT shows main mode 6; then, only when params.arm, arm
// (command 400) the same way; without it the pilot arms. Flight time t = 0 when OFFBOARD and armed
// are both seen. Trajectory positions are absolute, in the vehicle's local frame (ENU of PX4's
// local origin).
//
// Hover calibration (the mission's controller.normalizer.calibrate_hover_s = S > 0, `fly
// --calibrate-hover S` or the scenario's thrust.calibrate_hover; control/hover_calibration.hpp):
// when OFFBOARD and armed are both seen, the bridge first hovers S seconds (whole controller
// periods) at trajectory(0) (its position and yaw, zero velocity and acceleration), compensation
// on, no fault injected, and flight time t = 0 is put S seconds later: the hover's periods run at
// t in [-S, 0) (their log rows too: every metric ignores t < 0) and it is part of the mission
// phase, under the same failsafes. At t = 0 the estimate (the median over the hover's second
// half) is accepted -- the normaliser takes it, the observer is reset (event calibration), the
// mission starts (event mission_start) -- or refused (more than 30 % from thrust.hover, not
// settled, or no estimate): event calibration, controlled land, status not_flown with the
// reason. A failsafe or an interrupt during the hover ends it as it would the mission, and the
// flight is not_flown.
//
// Failsafe policy, looked at in this order every period of the mission and of the landings (each
// failsafe an event: events(), summary.json, a line on stderr):
//   vehicle disarmed (kill switch, PX4 landed or crashed) -> done: nothing to fly or land any more;
//        during the mission that cuts it short (the disarm is looked at before the mode: a
//        disarmed vehicle that also left OFFBOARD is not a pilot taking over).
//   vehicle leaves OFFBOARD            -> pilot: the controller is not stepped (integrators and
//        observer frozen), the last command keeps streaming (PX4 needs it to return to OFFBOARD),
//        the mode is never requested again. Back in OFFBOARD -> the mission goes on.
//   state older than state_timeout_s (its age) -> hover: the controller is not stepped (observer
//   and
//        integrators hold), the last thrust it computed is commanded with zero body rates, the
//        reference becomes the last good position; state back within land_after_s -> mission
//        resumes; stale longer -> blind land (below). Not once the touchdown ramp runs.
//   outside the geofence box           -> controlled land.
//   thrust margin (control/fault_monitor.hpp: the thrust left above hover, from the observer's
//        estimate, below failsafe.thrust_margin)  -> controlled land, at land_speed_mps, or while
//        hovering is out of reach at the faster stopping descent; looked at after each mission
//        step (stc-sto, stc-only, inertial-sto). The fault alarm on the same estimate is an event
//        (fault_detected, fault_cleared) and the log's `alarm` column, and changes nothing.
//   end of the mission                 -> controlled land (completed); with the pilot holding the
//        vehicle -> done, nothing for fly to land.
//   request_land() (SIGINT/SIGTERM)    -> controlled land.
// On receipt, before the policy: a non-finite state -> sample dropped, controller reset (observer
// + integrators); an ODOMETRY reset_counter change -> controller reset, sample used. Thrust, tilt
// and body-rate limits are the controller's; every setpoint is checked finite and its thrust
// clamped to [0, 1] before it goes on the wire.
// Landing:
//   controlled  x, y held where it started, z_d descends at land_speed_mps to
//               ground_z_m - kLandTargetBelowGroundM, compensation on, the mission's artificial
//               fault no longer injected; below ground_z_m + kTouchdownHeightM (or after
//               land_timeout_s) the thrust ramps to 0 over kThrustRampS (a state going stale during
//               the ramp no longer triggers the hover), then a disarm is sent (with params.arm) and
//               the bridge is done;
//   blind       open loop on lost state: kBlindSettleThrottle x the hover throttle for
//               kBlindSettleS, then the hover throttle (about kBlindDescentMps down) for the time
//               the last height needs, then a kThrustRampS ramp to 0; a state arriving meanwhile
//               switches to the controlled land.
//   The vehicle disarming (PX4's land detector) ends any landing at once, whatever mode it reports.
//
// How the flight ended (outcome(), summary.json "status" and "failure"):
//   not_flown  the mission never started: start-up failed (no vehicle, OFFBOARD not confirmed or
//              refused, not armed within startup_timeout_s), the vehicle was too far from
//              trajectory(0) or left OFFBOARD during start-up, or request_land() came first;
//   aborted    the mission started but did not run to its end: request_land() (by the user),
//              state lost (blind land), geofence, the vehicle disarmed, the pilot still had the
//              vehicle when the mission ended, or stop_now(); the first such cause is the failure;
//   completed  the mission ran to its end in OFFBOARD (what happens while landing after it does
//              not change this: see the events and failsafes), except:
//   crashed    after the mission started, a state at ground contact (height above ground_z_m at
//              most kGroundContactHeightM) showed the vehicle descending faster than
//              hard_touchdown_mps (event hard_touchdown): whatever else happened, the flight
//              failed. fly only knows what the states it receives show: a touchdown while the state
//              was lost is not seen (that flight is aborted for the lost state).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "supertwist/bridge/mission.hpp"
#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/control/hover_calibration.hpp"
#include "supertwist/control/reference/trajectory.hpp"
#include "supertwist/control/reference/yaw_feed_forward.hpp"
#include "supertwist/control/state_predictor.hpp"
#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/link_counters.hpp"
#include "supertwist/mavlink/link_io.hpp"
#include "supertwist/mavlink/time_sync.hpp"
#include "supertwist/mavlink/vehicle_state.hpp"
#include "supertwist/record/flight_log.hpp"

namespace supertwist::bridge {

// The fixed numbers of the policy (see the top of this file).
/// Controlled land: z_d stops this far below the ground, so that the descent pushes on until the
/// vehicle is down [m].
inline constexpr Scalar kLandTargetBelowGroundM = control::kDescentTargetBelowGroundM;
/// Controlled land: below ground_z_m + this the vehicle has touched down [m].
inline constexpr Scalar kTouchdownHeightM = 0.15;
/// Both landings end with the thrust ramped linearly to 0 over this [s].
inline constexpr Scalar kThrustRampS = 1.0;
/// Blind land: first this fraction of the hover throttle (a gentle start down) ...
inline constexpr Scalar kBlindSettleThrottle = 0.9;
/// ... for this long [s];
inline constexpr Scalar kBlindSettleS = 1.0;
/// then the hover throttle, assumed to leave the vehicle descending at about this speed, for the
/// time the last known height needs at it [m/s].
inline constexpr Scalar kBlindDescentMps = 1.0;
/// A deadline overrun counts as the periods it lasted in the controller's step, at most this many.
inline constexpr int kMaxStepPeriods = 5;
/// Datagrams read per step at most: a flood cannot stall the loop (at 200 Hz, 51 200 datagrams/s
/// are read; more wait in the socket's buffer, and what overflows it the kernel drops).
inline constexpr int kMaxDatagramsPerStep = 256;
/// A state at most this high above ground_z_m is at ground contact: its vertical speed is the
/// touchdown's [m].
inline constexpr Scalar kGroundContactHeightM = 0.25;

/// An axis-aligned box in the world frame (ENU) [m]. Disabled while any bound is NaN.
struct GeofenceBox {
  Vec3 min_W = Vec3::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  Vec3 max_W = Vec3::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  [[nodiscard]] bool enabled() const noexcept { return !min_W.hasNaN() && !max_W.hasNaN(); }
  [[nodiscard]] bool contains(const Vec3& x_W) const noexcept {
    return !enabled() ||
           ((x_W.array() >= min_W.array()).all() && (x_W.array() <= max_W.array()).all());
  }
};

struct OffboardBridgeParams {
  std::uint8_t own_sysid = 245;    ///< Our MAVLink system id (MAVSDK's default companion id).
  std::uint8_t own_compid = 191;   ///< MAV_COMP_ID_ONBOARD_COMPUTER.
  std::uint8_t target_sysid = 1;   ///< The vehicle (PX4 default 1).
  std::uint8_t target_compid = 1;  ///< PX4's autopilot component.
  /// MAVLink 2 signing (mavlink/signing.hpp): every frame sent is signed, and only frames signed
  /// with the same key are read. Unset: unsigned, and signed frames are rejected.
  std::optional<mavlink::SigningConfig> signing;
  bool arm = false;  ///< Send the arm command (otherwise the pilot arms).
  /// A state older than this (its age: see "Time" at the top of this file) -> hover [s], > 0.
  /// Also the longest a state is carried forward by the prediction.
  Scalar state_timeout_s = 0.25;
  /// Run TIMESYNC with the vehicle (requests at 10 Hz, its requests answered). Off: state ages
  /// from arrival times, no prediction.
  bool timesync = true;
  /// State-age compensation (see "Time" at the top of this file); needs TIMESYNC.
  bool predict = true;
  Scalar land_after_s = 1.0;          ///< Hover on stale state this long -> blind land [s], > 0.
  Scalar setpoint_warmup_s = 1.2;     ///< Setpoints streamed before DO_SET_MODE [s], > 1 (PX4).
  Scalar command_retry_s = 0.5;       ///< Resend an unacknowledged command after [s], > 0.
  Scalar startup_timeout_s = 15.0;    ///< Vehicle, OFFBOARD and armed within this [s], > 0.
  Scalar heartbeat_period_s = 1.0;    ///< Our HEARTBEAT period [s], in [0.5, 1] (1-2 Hz).
  Scalar max_start_distance_m = 1.0;  ///< Refuse to start farther than this from trajectory(0) [m].
  Scalar duration_s = std::numeric_limits<Scalar>::quiet_NaN();  ///< NaN: the mission's.
  GeofenceBox geofence;                                          ///< Disabled by default.
  Scalar land_speed_mps = 0.5;   ///< Controlled descent rate [m/s], > 0.
  Scalar ground_z_m = 0.0;       ///< Height of the ground in the world frame [m].
  Scalar land_timeout_s = 30.0;  ///< Give up a landing after this [s].
  /// Descending faster than this at ground contact is a hard touchdown: the flight crashed
  /// [m/s], > land_speed_mps.
  Scalar hard_touchdown_mps = 1.0;
  void validate() const;  ///< Throws std::invalid_argument naming the bad field.
};

enum class BridgePhase : std::uint8_t {
  kConnecting = 0,   ///< Waiting for the vehicle's HEARTBEAT and state.
  kWarmup,           ///< Streaming setpoints before asking for OFFBOARD.
  kRequestOffboard,  ///< DO_SET_MODE sent, waiting for ACK + heartbeat.
  kArming,           ///< Arm sent (or waiting for the pilot to arm).
  kMission,          ///< Flying the mission.
  kLanding,          ///< Controlled land (position-controlled descent, then thrust ramp).
  kBlindLanding,     ///< Open-loop land on lost state.
  kDone,             ///< Landed, mission over, or handed to the pilot; nothing more to do.
  kFailed,           ///< Start-up failed (no vehicle, mode refused, too far from the start).
};
const char* to_string(BridgePhase p) noexcept;

/// Bits of the log's `failsafe` column.
enum FailsafeBits : std::uint8_t {
  kFailsafeStaleState = 1,  ///< Hover on stale state.
  kFailsafeBlindLand = 2,   ///< Open-loop land.
  kFailsafePilot = 4,       ///< Not in OFFBOARD: controller frozen.
  kFailsafeLand = 8,        ///< Controlled land (geofence, interrupt, end of mission).
  kFailsafeGeofence = 16,   ///< The state is outside the geofence.
  kFailsafeThrustMargin =
      32,  ///< The thrust-margin failsafe triggered (control/fault_monitor.hpp).
};

enum class BridgeEventKind : std::uint8_t {
  kInfo,
  kVehicleFound,
  kOffboardRequested,
  kOffboardConfirmed,
  kArmRequested,
  kArmed,
  kMissionStart,
  kStateTimeout,  ///< failsafe: hover
  kStateRecovered,
  kBlindLand,       ///< failsafe
  kNonFiniteState,  ///< failsafe: reset
  kEstimatorReset,  ///< failsafe: reset (reset_counter)
  kOffboardLost,    ///< failsafe: pilot has control
  kOffboardRegained,
  kGeofence,   ///< failsafe: land
  kInterrupt,  ///< failsafe: land (SIGINT/SIGTERM)
  kMissionComplete,
  kLanding,
  kLanded,
  kStartupFailed,
  kVehicleDisarmed,  ///< failsafe: the vehicle disarmed during the mission
  kHardTouchdown,    ///< failsafe: ground contact faster than hard_touchdown_mps (crashed)
  kCalibration,      ///< The hover calibration started, was accepted or refused.
  kFaultDetected,    ///< The fault alarm was raised (control/fault_monitor.hpp).
  kFaultCleared,     ///< ... and cleared.
  kThrustMargin,     ///< failsafe: the thrust left above hover fell below the margin: land
};
const char* to_string(BridgeEventKind k) noexcept;
/// True for the kinds that are failsafes (counted in summary.json's "failsafes").
bool is_failsafe(BridgeEventKind k) noexcept;

struct BridgeEvent {
  std::int64_t mono_ns = 0;    ///< Clock time [ns].
  Scalar t = 0.0;              ///< Flight time [s]; NaN before the mission starts.
  Scalar since_start_s = 0.0;  ///< Time since the bridge was created [s].
  BridgeEventKind kind = BridgeEventKind::kInfo;
  std::string text;
};

/// How the flight ended (summary.json "status"; see the top of this file).
enum class MissionStatus : std::uint8_t { kNotFlown, kAborted, kCompleted, kCrashed };
/// "not_flown", "aborted", "completed", "crashed" (the words of summary.json).
const char* to_string(MissionStatus s) noexcept;

/// How the flight ended (see the top of this file).
struct BridgeOutcome {
  MissionStatus status = MissionStatus::kNotFlown;
  std::string failure;           ///< Why it was not flown or was cut short; empty when completed.
  bool stopped_by_user = false;  ///< Cut short by request_land() (an interrupt), not a failsafe.
  bool stopped_at_once = false;  ///< stop_now(): the bridge quit without landing.
  /// What stop_now() left undone ("stopped at once by a second SIGINT at t = ..., not landed by
  /// fly"), also appended to an aborted flight's failure; empty without stop_now() in flight.
  std::string stop_note;
  /// A state at ground contact was seen after the mission started (kGroundContactHeightM); then the
  /// fastest descent among them: flight time [s], height [m, ENU], vertical speed [m/s, negative
  /// down]. kCrashed when that speed exceeded hard_touchdown_mps.
  bool ground_contact = false;
  Scalar touchdown_t_s = 0.0;
  Scalar touchdown_z_m = 0.0;
  Scalar touchdown_vz_mps = 0.0;
};

/// What the bridge counted on the link.
struct BridgeLinkStats : mavlink::LinkCounters {
  std::uint64_t before_vehicle = 0;   ///< Vehicle frames before its first HEARTBEAT (dropped).
  std::uint64_t rejected_states = 0;  ///< Unsupported frame, bad quaternion or non-finite state.
  std::uint64_t states = 0;           ///< Accepted states.
  std::uint64_t setpoints_sent = 0;
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t commands_sent = 0;
  std::uint64_t send_errors = 0;
};

/// Where the states' ages come from (summary.json fly.link.time_source).
enum class TimeSource : std::uint8_t {
  kArrival,   ///< Arrival times: no TIMESYNC (off, or the vehicle did not answer).
  kTimesync,  ///< The vehicle's timestamps mapped to our clock by TIMESYNC.
};
const char* to_string(TimeSource s) noexcept;  ///< "arrival", "timesync"

/// Ages and clocks as the bridge measured them (summary.json fly.link).
struct BridgeTimeStats {
  TimeSource time_source = TimeSource::kArrival;
  bool predict = false;             ///< The prediction ran (predict on, and time from TIMESYNC).
  bool synced = false;              ///< TIMESYNC's offset is usable now.
  Scalar clock_offset_s = 0;        ///< Our clock minus the vehicle's [s] (NaN unsynced).
  Scalar drift_ppm = 0;             ///< Of the vehicle's clock against ours.
  Scalar rtt_s = 0, min_rtt_s = 0;  ///< TIMESYNC's round trip: filtered, shortest [s] (NaN: none).
  Scalar command_delay_s = 0;       ///< One way, rtt / 2, as the prediction used it [s].
  /// The state's age when it arrived (its sample instant to the kernel's receive time) and when
  /// the controller used it, over the mission [s]: median, p99, max (NaN when there were none;
  /// arrival ages only with TIMESYNC).
  Scalar arrival_age_p50_s = 0, arrival_age_p99_s = 0, arrival_age_max_s = 0;
  Scalar use_age_p50_s = 0, use_age_p99_s = 0, use_age_max_s = 0;
  std::uint64_t predicted_steps = 0;   ///< Controller steps on a predicted state.
  std::uint64_t duplicate_states = 0;  ///< States with the timestamp of the last one (dropped).
  std::uint64_t reordered_states = 0;  ///< States older than the last one (dropped).
  std::uint64_t future_stamps = 0;     ///< Stamped after they arrived (arrival time used).
  mavlink::TimeSyncStats timesync;
};

/// Extra log columns beyond docs/design.md's (after comp_active).
struct BridgeRowExtra {
  Scalar state_age_s = 0.0;   ///< Age of the state the row used [s].
  std::uint8_t failsafe = 0;  ///< FailsafeBits.
  std::uint8_t phase = 0;     ///< BridgePhase.
  std::uint8_t offboard = 0;  ///< Heartbeat shows OFFBOARD.
};

class OffboardBridge {
 public:
  /// Throws std::invalid_argument on a bad mission or parameter. `io` and `clock` must outlive the
  /// bridge.
  OffboardBridge(const Mission& mission, const OffboardBridgeParams& params, mavlink::PacketIo& io,
                 const mavlink::Clock& clock);

  /// One controller period at clock.now_ns() (see the order above).
  void step();
  /// Asks for a controlled land (SIGINT/SIGTERM); `why` ("SIGINT") goes into the event and the
  /// failure. Before the mission it stops the start-up (nothing was armed by a mission).
  void request_land(const std::string& why);
  /// Gives up at once, without landing (a second signal); `why` goes into the event. The caller
  /// stops stepping the bridge; PX4's offboard-loss failsafe then has the vehicle.
  void stop_now(const std::string& why);
  /// How the flight ended so far (final once finished() or after stop_now()).
  [[nodiscard]] BridgeOutcome outcome() const;

  [[nodiscard]] BridgePhase phase() const noexcept { return phase_; }
  [[nodiscard]] bool finished() const noexcept {
    return phase_ == BridgePhase::kDone || phase_ == BridgePhase::kFailed;
  }
  [[nodiscard]] bool failed() const noexcept { return phase_ == BridgePhase::kFailed; }
  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] Scalar duration_s() const noexcept { return duration_s_; }
  [[nodiscard]] const std::vector<BridgeEvent>& events() const noexcept { return events_; }
  [[nodiscard]] const record::FlightLog& log() const noexcept { return log_; }
  [[nodiscard]] const std::vector<BridgeRowExtra>& log_extra() const noexcept { return extra_; }
  [[nodiscard]] BridgeLinkStats link_stats() const noexcept;
  /// Ages and clocks (BridgeTimeStats); sorts the logged ages, so not for the loop.
  [[nodiscard]] BridgeTimeStats time_stats() const;
  [[nodiscard]] TimeSource time_source() const noexcept { return time_source_; }
  [[nodiscard]] const mavlink::TimeSync& timesync() const noexcept { return timesync_; }
  [[nodiscard]] const OffboardBridgeParams& params() const noexcept { return p_; }
  [[nodiscard]] const Mission& mission() const noexcept { return mission_; }
  [[nodiscard]] const control::OuterLoopController& controller() const noexcept { return *ctrl_; }
  [[nodiscard]] bool vehicle_offboard() const noexcept { return offboard_; }
  [[nodiscard]] bool vehicle_armed() const noexcept { return armed_; }
  [[nodiscard]] bool has_vehicle() const noexcept { return have_peer_; }
  [[nodiscard]] const mavlink::UdpAddress& vehicle_address() const noexcept { return peer_; }
  /// The last SET_ATTITUDE_TARGET sent (as on the wire).
  [[nodiscard]] const mavlink::SetAttitudeTarget& last_setpoint() const noexcept {
    return last_sp_;
  }
  [[nodiscard]] std::uint8_t failsafe_bits() const noexcept { return failsafe_; }
  /// The fault alarm and the thrust-margin monitor (empty for a controller without an observer).
  [[nodiscard]] const std::optional<control::FaultAlarm>& alarm() const noexcept { return alarm_; }
  [[nodiscard]] const std::optional<control::ThrustMarginMonitor>& thrust_margin() const noexcept {
    return margin_;
  }
  /// The hover calibration's length (whole controller periods) [s]; 0: none.
  [[nodiscard]] Scalar calibration_seconds() const noexcept { return calib_s_; }
  /// True while the calibration hover flies (t < 0 in the mission phase).
  [[nodiscard]] bool calibrating() const noexcept { return calibrating_; }
  /// The calibration's result once it is over (accepted, refused or cut short); empty before, and
  /// without a calibration.
  [[nodiscard]] const std::optional<control::HoverCalibrationResult>& calibration() const noexcept {
    return calibration_;
  }

 private:
  void receive(std::int64_t now);
  /// A frame of the vehicle's, arrived at rx (our clock).
  void on_frame(const mavlink::Frame& f, std::int64_t now, std::int64_t rx);
  /// A state that arrived at rx, stamped remote_ns on the vehicle's clock (-1: not stamped).
  void accept_state(const mavlink::VehicleState& s, std::int64_t now, std::int64_t rx,
                    std::int64_t remote_ns);
  /// At the end of the warm-up: time from TIMESYNC if it is synced, else from arrivals (event).
  void choose_time_source(std::int64_t now);
  /// True when this step's controller runs on a predicted state.
  [[nodiscard]] bool predicting() const noexcept;
  /// The one-way delay of a command, rtt / 2, within [0, state_timeout_s] [ns].
  [[nodiscard]] std::int64_t command_delay_ns() const noexcept;
  /// A state at ground contact after the mission started: the fastest descent among them, and a
  /// hard touchdown once it exceeds hard_touchdown_mps.
  void watch_touchdown(const mavlink::VehicleState& s, std::int64_t now);
  /// Start-up: the PX4 sequence (see the top of this file).
  void startup(std::int64_t now);
  /// One period of the mission or a landing: failsafe policy, mission step, setpoint stream.
  void fly(std::int64_t now);

  // Failsafe policy, in the order fly() applies it; false: the bridge is done for this period.
  [[nodiscard]] bool watch_armed(std::int64_t now, Scalar t);
  void watch_offboard(std::int64_t now, Scalar t);
  void watch_state_age(std::int64_t now, Scalar t);
  void watch_geofence(std::int64_t now, Scalar t);
  [[nodiscard]] bool watch_mission_end(std::int64_t now, Scalar t);
  void update_failsafe_bits() noexcept;
  /// t >= 0 during the calibration hover: accept (start the mission) or refuse (land).
  void finish_calibration(std::int64_t now);
  /// After an accepted calibration: starts the mission at this step (true) once the altitude has
  /// settled, or when the wait (calib_s_) is over.
  bool settle_step(std::int64_t now, Scalar t);

  /// What one period commands and logs.
  struct StepCommand {
    control::TrajectoryPoint ref;  ///< The reference of the period (logged).
    bool comp = true;              ///< Compensation on.
    Vec3 rates = Vec3::Zero();     ///< Body rates [rad/s], FLU.
    Scalar throttle = 0.0;         ///< Normalised thrust.
    Scalar f_loss = 0.0;           ///< Loss injected at the command [N].
    bool fault_active = false;
    /// With attitude setpoints: the controller's attitude and yaw-rate feed-forward (false: a
    /// level attitude at the held yaw, the attitude form of zero rates).
    bool attitude = false;
    Quat q_d = Quat::Identity();
    Scalar yaw_rate = 0.0;
  };
  // The mission step.
  [[nodiscard]] control::TrajectoryPoint reference(std::int64_t now, Scalar t, bool& comp);
  /// After a mission step: the fault alarm (events) and the thrust-margin failsafe (land).
  void monitor(std::int64_t now, Scalar t, bool fault_active);
  void hover_command(Scalar t, StepCommand& c) const;
  void controller_command(std::int64_t now, Scalar t, StepCommand& c);
  /// f_loss and the throttle of `cmd` with the mission's fault injected at t.
  void inject_fault(Scalar t, const control::Command& cmd, StepCommand& c) const;

  // Landing.
  void start_land(std::int64_t now, const char* why);
  [[nodiscard]] control::TrajectoryPoint landing_reference(std::int64_t now);
  /// Touchdown (or land timeout) -> the thrust ramp to 0, then the disarm and done.
  void landing_ramp(std::int64_t now, StepCommand& c);
  void start_blind_land(std::int64_t now, Scalar t);
  [[nodiscard]] Scalar blind_land_throttle(std::int64_t now);

  /// Records the first reason the mission was cut short (ignored before it starts, after it
  /// completed, or when a reason is already known).
  void cut_short(std::string why, bool by_user);
  void send_command(std::uint16_t command, float p1, float p2, std::int64_t now);
  void send_setpoint(const Vec3& omega_B, Scalar throttle, std::int64_t now);
  /// The attitude form (mission_.attitude_setpoints): q_d, the world yaw-rate feed-forward.
  void send_attitude_setpoint(const Quat& q_d, Scalar yaw_rate, Scalar throttle, std::int64_t now);
  /// The period's setpoint in the mission's form; records it in history_.
  void stream(const StepCommand& c, std::int64_t now);
  void send_heartbeat(std::int64_t now);
  void event(BridgeEventKind k, std::int64_t now, std::string text);
  void log_step(Scalar t, const control::TrajectoryPoint& ref, Scalar throttle, Scalar f_loss,
                bool fault_active, bool comp, std::int64_t now);
  [[nodiscard]] Scalar flight_time(std::int64_t now) const noexcept;
  [[nodiscard]] control::Measurement measurement() const noexcept;

  Mission mission_;
  OffboardBridgeParams p_;
  mavlink::PacketIo* io_;
  const mavlink::Clock* clock_;
  std::shared_ptr<const control::Trajectory> traj_;
  std::unique_ptr<control::OuterLoopController> ctrl_;
  std::optional<control::FaultAlarm> alarm_;            ///< With a thrust-loss observer
  std::optional<control::ThrustMarginMonitor> margin_;  ///< Likewise
  mavlink::Sender sender_;
  mavlink::Parser parser_;
  mavlink::TimeSync timesync_;
  std::int64_t period_ns_;
  Scalar dt_;
  Scalar duration_s_;

  BridgePhase phase_ = BridgePhase::kConnecting;
  std::int64_t created_ns_ = 0;
  std::int64_t phase_since_ns_ = 0;
  std::int64_t last_hb_sent_ns_ = std::numeric_limits<std::int64_t>::min() / 2;
  std::int64_t last_cmd_sent_ns_ = 0;
  std::uint16_t pending_cmd_ = 0;
  bool cmd_acked_ = false;
  std::int64_t mission_t0_ns_ = 0;
  std::int64_t last_step_ns_ = 0;

  // Vehicle.
  bool have_peer_ = false;
  mavlink::UdpAddress peer_{};
  bool offboard_ = false;
  bool armed_ = false;
  bool offboard_seen_in_mission_ = true;
  bool have_state_ = false;
  mavlink::VehicleState state_{};
  std::int64_t state_ns_ = 0;  ///< The state's instant on our clock (its arrival without TIMESYNC)
  bool have_remote_ = false;
  std::int64_t state_remote_ns_ = 0;  ///< Its stamp on the vehicle's clock

  // Time.
  TimeSource time_source_ = TimeSource::kArrival;
  bool time_source_chosen_ = false;
  control::CommandHistory history_;  ///< What was sent, for the prediction
  std::vector<float> arrival_ages_;  ///< [s], reserved; mission states only
  std::uint64_t predicted_steps_ = 0, duplicate_states_ = 0, reordered_states_ = 0,
                future_stamps_ = 0;
  bool have_reset_counter_ = false;
  std::uint8_t reset_counter_ = 0;
  bool odometry_seen_ = false;
  bool have_att_ = false;
  mavlink::AttitudeQuaternion att_{};

  // Failsafes.
  std::uint8_t failsafe_ = 0;
  bool stale_ = false;
  std::int64_t stale_since_ns_ = 0;
  Vec3 hold_position_ = Vec3::Zero();
  Scalar hold_throttle_ = 0.0;
  Scalar hold_f_th_ = 0.0;
  Scalar blind_descent_s_ = 0.0;
  bool land_ramp_ = false;
  std::int64_t land_ramp_ns_ = 0;
  Scalar land_ramp_from_ = 0.0;
  Vec3 land_start_ = Vec3::Zero();
  Scalar land_yaw_ = 0.0;
  std::int64_t land_start_ns_ = 0;
  control::TrajectoryPoint land_ref_;  ///< The descent's reference now (z_d moves)
  std::int64_t land_last_ns_ = 0;      ///< When it last moved
  bool pilot_ = false;
  Scalar pilot_since_t_ = 0.0;

  // Hover calibration.
  Scalar calib_s_ = 0.0;
  bool calibrating_ = false;  ///< the calibration hover or the settling after it
  bool settling_ = false;     ///< accepted; holding trajectory(0) until the altitude settles
  std::int64_t settle_since_ns_ = 0;
  control::HoverSettle settle_;
  std::optional<control::HoverCalibrator> calibrator_;
  std::optional<control::HoverCalibrationResult> calibration_;

  // Outcome.
  bool mission_started_ = false;
  bool mission_completed_ = false;
  bool ground_contact_ = false;
  bool hard_touchdown_ = false;
  Scalar touchdown_t_ = 0.0, touchdown_z_ = 0.0, touchdown_vz_ = 0.0;
  std::string touchdown_text_;
  bool stopped_at_once_ = false;
  bool cut_by_user_ = false;
  std::string cut_reason_;
  std::string not_flown_reason_;
  std::string stop_note_;
  std::string last_refusal_;  ///< The vehicle's latest refusal of a command (start-up failure text)

  mavlink::SetAttitudeTarget last_sp_{};
  Scalar last_throttle_ = 0.0;
  Vec3 last_rates_ = Vec3::Zero();
  Quat last_q_d_ = Quat::Identity();
  Scalar last_yaw_rate_ = 0.0;
  std::int64_t ref_yaw_ns_ = 0;  ///< For the yaw-rate feed-forward: the last controller period,
  BridgePhase ref_yaw_phase_ = BridgePhase::kConnecting;  ///< its phase,
  control::YawFeedForward yaw_ff_;                        ///< and its psi_d
  BridgeLinkStats stats_{};
  std::array<std::uint8_t, 2048> rx_{};
  std::vector<BridgeEvent> events_;
  record::FlightLog log_;
  std::vector<BridgeRowExtra> extra_;
};

}  // namespace supertwist::bridge
