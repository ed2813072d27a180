#include "supertwist/bridge/offboard_bridge.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

#include "supertwist/control/baselines/cascaded_pid_controller.hpp"
#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/fault/command_injection.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"
#include "supertwist/record/log_row.hpp"

namespace supertwist::bridge {

using namespace mavlink;  // the MAVLink vocabulary: messages, constants, codec, PacketIo, Clock

namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr Scalar kNoStateAgeS = 1e9;  // the age of a state never received: older than any timeout

std::int64_t ns(Scalar s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
Scalar seconds(std::int64_t ns) { return static_cast<Scalar>(ns) * 1e-9; }

void require(bool ok, const char* field, Scalar v, const char* range) {
  if (!ok) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s = %g is out of range (allowed %s)", field, v, range);
    throw std::invalid_argument(buf);
  }
}

template <typename... Args>
std::string fmt(const char* f, Args... args) {  // event text only: never on the hot path
  char buf[200];
  std::snprintf(buf, sizeof buf, f, static_cast<double>(args)...);
  return buf;
}

const char* command_name(std::uint16_t c) {
  return c == kMavCmdDoSetMode            ? "DO_SET_MODE"
         : c == kMavCmdComponentArmDisarm ? "ARM_DISARM"
                                          : "command";
}

const char* result_name(std::uint8_t r) {
  switch (r) {
    case kMavResultAccepted:
      return "ACCEPTED";
    case kMavResultTemporarilyRejected:
      return "TEMPORARILY_REJECTED";
    case kMavResultDenied:
      return "DENIED";
    case kMavResultUnsupported:
      return "UNSUPPORTED";
    case kMavResultFailed:
      return "FAILED";
    default:
      return "other";
  }
}
}  // namespace

void OffboardBridgeParams::validate() const {
  require(state_timeout_s > 0 && state_timeout_s < 10, "state_timeout", state_timeout_s,
          "(0, 10) s");
  require(land_after_s > 0 && land_after_s < 60, "land_after", land_after_s, "(0, 60) s");
  require(setpoint_warmup_s > 1.0 && setpoint_warmup_s < 30, "setpoint_warmup", setpoint_warmup_s,
          "(1, 30) s: PX4 wants more than 1 s of setpoints");
  require(command_retry_s > 0 && command_retry_s < 10, "command_retry", command_retry_s,
          "(0, 10) s");
  require(startup_timeout_s > 0, "startup_timeout", startup_timeout_s, "> 0 s");
  require(heartbeat_period_s >= 0.5 && heartbeat_period_s <= 1.0, "heartbeat_period",
          heartbeat_period_s, "[0.5, 1] s");
  require(max_start_distance_m > 0, "max_start_distance", max_start_distance_m, "> 0 m");
  require(std::isnan(duration_s) || (duration_s > 0 && duration_s < 1e6), "duration", duration_s,
          "(0, 1e6) s");
  require(land_speed_mps > 0 && land_speed_mps <= 3, "land_speed", land_speed_mps, "(0, 3] m/s");
  require(std::isfinite(ground_z_m), "ground_z", ground_z_m, "finite");
  require(land_timeout_s > 0, "land_timeout", land_timeout_s, "> 0 s");
  require(hard_touchdown_mps > land_speed_mps && hard_touchdown_mps <= 20, "hard_touchdown",
          hard_touchdown_mps, "(land_speed, 20] m/s");
  if (geofence.enabled()) {
    for (int i = 0; i < 3; ++i) {
      require(geofence.min_W(i) < geofence.max_W(i), "geofence.min", geofence.min_W(i),
              "< geofence.max");
    }
  }
}

void Mission::validate() const {
  if (trajectory == nullptr) throw std::invalid_argument("mission.trajectory: missing");
  require(controller_hz >= 1 && controller_hz <= 1000, "mission.controller_hz", controller_hz,
          "[1, 1000] Hz");
  require(duration_s > 0 && duration_s < 1e6, "mission.duration", duration_s, "(0, 1e6) s");
  require(controller.model.mass_kg > 0, "mission.controller.model.mass", controller.model.mass_kg,
          "> 0 kg");
  fault.validate();
  compensation.validate();
  alarm.validate();
  failsafe.validate();
}

const char* to_string(MissionStatus s) noexcept {
  switch (s) {
    case MissionStatus::kNotFlown:
      return "not_flown";
    case MissionStatus::kAborted:
      return "aborted";
    case MissionStatus::kCompleted:
      return "completed";
    case MissionStatus::kCrashed:
      return "crashed";
  }
  return "?";
}

const char* to_string(BridgePhase p) noexcept {
  switch (p) {
    case BridgePhase::kConnecting:
      return "connecting";
    case BridgePhase::kWarmup:
      return "warmup";
    case BridgePhase::kRequestOffboard:
      return "request-offboard";
    case BridgePhase::kArming:
      return "arming";
    case BridgePhase::kMission:
      return "mission";
    case BridgePhase::kLanding:
      return "landing";
    case BridgePhase::kBlindLanding:
      return "blind-landing";
    case BridgePhase::kDone:
      return "done";
    case BridgePhase::kFailed:
      return "failed";
  }
  return "?";
}

const char* to_string(BridgeEventKind k) noexcept {
  switch (k) {
    case BridgeEventKind::kInfo:
      return "info";
    case BridgeEventKind::kVehicleFound:
      return "vehicle_found";
    case BridgeEventKind::kOffboardRequested:
      return "offboard_requested";
    case BridgeEventKind::kOffboardConfirmed:
      return "offboard_confirmed";
    case BridgeEventKind::kArmRequested:
      return "arm_requested";
    case BridgeEventKind::kArmed:
      return "armed";
    case BridgeEventKind::kMissionStart:
      return "mission_start";
    case BridgeEventKind::kStateTimeout:
      return "state_timeout";
    case BridgeEventKind::kStateRecovered:
      return "state_recovered";
    case BridgeEventKind::kBlindLand:
      return "blind_land";
    case BridgeEventKind::kNonFiniteState:
      return "nonfinite_state";
    case BridgeEventKind::kEstimatorReset:
      return "estimator_reset";
    case BridgeEventKind::kOffboardLost:
      return "offboard_lost";
    case BridgeEventKind::kOffboardRegained:
      return "offboard_regained";
    case BridgeEventKind::kGeofence:
      return "geofence";
    case BridgeEventKind::kInterrupt:
      return "interrupt";
    case BridgeEventKind::kMissionComplete:
      return "mission_complete";
    case BridgeEventKind::kLanding:
      return "landing";
    case BridgeEventKind::kLanded:
      return "landed";
    case BridgeEventKind::kStartupFailed:
      return "startup_failed";
    case BridgeEventKind::kVehicleDisarmed:
      return "vehicle_disarmed";
    case BridgeEventKind::kHardTouchdown:
      return "hard_touchdown";
    case BridgeEventKind::kCalibration:
      return "calibration";
    case BridgeEventKind::kFaultDetected:
      return "fault_detected";
    case BridgeEventKind::kFaultCleared:
      return "fault_cleared";
    case BridgeEventKind::kThrustMargin:
      return "thrust_margin";
  }
  return "?";
}

const char* to_string(TimeSource s) noexcept {
  return s == TimeSource::kTimesync ? "timesync" : "arrival";
}

bool is_failsafe(BridgeEventKind k) noexcept {
  switch (k) {
    case BridgeEventKind::kStateTimeout:
    case BridgeEventKind::kBlindLand:
    case BridgeEventKind::kNonFiniteState:
    case BridgeEventKind::kEstimatorReset:
    case BridgeEventKind::kOffboardLost:
    case BridgeEventKind::kGeofence:
    case BridgeEventKind::kInterrupt:
    case BridgeEventKind::kVehicleDisarmed:
    case BridgeEventKind::kHardTouchdown:
    case BridgeEventKind::kThrustMargin:
      return true;
    default:
      return false;
  }
}

namespace {
const OffboardBridgeParams& validated(const OffboardBridgeParams& p) {
  p.validate();
  return p;
}
const Mission& validated(const Mission& m) {
  m.validate();
  return m;
}
}  // namespace

OffboardBridge::OffboardBridge(const Mission& mission, const OffboardBridgeParams& params,
                               PacketIo& io, const Clock& clock)
    : mission_(validated(mission)),
      p_(validated(params)),
      io_(&io),
      clock_(&clock),
      traj_(mission_.trajectory),
      ctrl_(control::make_outer_loop_controller(mission_.controller_kind, mission_.controller,
                                                mission_.pid)),
      sender_(p_.own_sysid, p_.own_compid),
      timesync_({}, p_.own_sysid),
      period_ns_(kNsPerS / mission_.controller_hz),
      dt_(1.0 / mission_.controller_hz),
      duration_s_(std::isnan(p_.duration_s) ? mission_.duration_s : p_.duration_s) {
  if (p_.signing) {
    sender_.enable_signing(*p_.signing);
    parser_.enable_signing(*p_.signing);
  }
  ctrl_->reset();
  created_ns_ = phase_since_ns_ = last_step_ns_ = clock_->now_ns();
  if (mission_.controller.normalizer.calibrate_hover_s > 0.0) {
    if (!ctrl_->supports_hover_calibration()) {
      throw std::invalid_argument(
          std::string("hover calibration needs the paper's observer: controller stc-sto or "
                      "stc-only (not ") +
          control::controller_kind_name(mission_.controller_kind) + ")");
    }
    calib_s_ = static_cast<Scalar>(std::llround(mission_.controller.normalizer.calibrate_hover_s *
                                                mission_.controller_hz)) *
               dt_;
    calibrator_.emplace(mission_.controller.normalizer.hover_thrust, calib_s_,
                        static_cast<Scalar>(mission_.controller_hz));
  }
  const auto rows =
      static_cast<std::size_t>((calib_s_ + duration_s_ + p_.land_timeout_s + 10.0) / dt_) + 16;
  log_.rows.reserve(rows);
  extra_.reserve(rows);
  arrival_ages_.reserve(rows);  // states come at most at the controller's rate here (mocap 120 Hz)
  events_.reserve(64);
  last_throttle_ = ctrl_->command().thrust_norm;
  if (ctrl_->estimates_thrust_loss()) {
    const Scalar hover_N = mission_.controller.model.mass_kg * mission_.controller.model.gravity;
    control::FailsafeParams fp = mission_.failsafe;
    fp.land_speed_mps = p_.land_speed_mps;  // fly's own controlled descent
    fp.max_descent_speed_mps = std::max(fp.max_descent_speed_mps, fp.land_speed_mps);
    alarm_.emplace(mission_.alarm, hover_N);
    margin_.emplace(fp, hover_N, ctrl_->normalizer().max_newtons(),
                    mission_.controller.model.gravity);
    log_.monitored = true;
    log_.alarm_enabled = mission_.alarm.enabled;
    log_.failsafe_enabled = mission_.failsafe.enabled;
    log_.alarm_events.reserve(record::FlightLog::kMaxAlarmEvents);
  }
}

BridgeLinkStats OffboardBridge::link_stats() const noexcept {
  BridgeLinkStats s = stats_;
  const mavlink::ParserStats& ps = parser_.stats();
  s.malformed += ps.malformed();
  s.unsigned_frames = ps.unsigned_frames;
  s.bad_signature = ps.bad_signature;
  s.replayed = ps.replayed;
  s.garbage_bytes = parser_.stats().discarded_bytes;
  return s;
}

namespace {
/// Median, p99 (nearest rank) and max of `v` (sorted here); NaN each when empty.
std::array<Scalar, 3> spread(std::vector<Scalar> v) {
  constexpr Scalar kNaN = std::numeric_limits<Scalar>::quiet_NaN();
  if (v.empty()) return {kNaN, kNaN, kNaN};
  std::sort(v.begin(), v.end());
  auto rank = [&](Scalar q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<Scalar>(v.size())));
    return v[std::clamp<std::size_t>(k, 1, v.size()) - 1];
  };
  return {rank(0.5), rank(0.99), v.back()};
}
}  // namespace

BridgeTimeStats OffboardBridge::time_stats() const {
  BridgeTimeStats s;
  s.time_source = time_source_;
  s.predict = predicted_steps_ > 0;
  s.synced = timesync_.synced();
  constexpr Scalar kNaN = std::numeric_limits<Scalar>::quiet_NaN();
  s.clock_offset_s = s.synced ? static_cast<Scalar>(timesync_.offset_ns()) * 1e-9 : kNaN;
  s.drift_ppm = s.synced ? timesync_.drift_ppm() : kNaN;
  s.rtt_s = timesync_.rtt_s();
  s.min_rtt_s = timesync_.min_rtt_s();
  s.command_delay_s = seconds(command_delay_ns());
  const auto arrival = spread(std::vector<Scalar>(arrival_ages_.begin(), arrival_ages_.end()));
  s.arrival_age_p50_s = arrival[0];
  s.arrival_age_p99_s = arrival[1];
  s.arrival_age_max_s = arrival[2];
  std::vector<Scalar> use;
  use.reserve(extra_.size());
  for (std::size_t k = 0; k < extra_.size(); ++k) {
    if (extra_[k].phase == static_cast<std::uint8_t>(BridgePhase::kMission) &&
        extra_[k].state_age_s >= 0 && k < log_.rows.size() && log_.rows[k].t >= 0) {
      use.push_back(extra_[k].state_age_s);
    }
  }
  const auto used = spread(std::move(use));
  s.use_age_p50_s = used[0];
  s.use_age_p99_s = used[1];
  s.use_age_max_s = used[2];
  s.predicted_steps = predicted_steps_;
  s.duplicate_states = duplicate_states_;
  s.reordered_states = reordered_states_;
  s.future_stamps = future_stamps_;
  s.timesync = timesync_.stats();
  return s;
}

Scalar OffboardBridge::flight_time(std::int64_t now) const noexcept {
  return phase_ >= BridgePhase::kMission ? seconds(now - mission_t0_ns_)
                                         : std::numeric_limits<Scalar>::quiet_NaN();
}

void OffboardBridge::event(BridgeEventKind k, std::int64_t now, std::string text) {
  events_.push_back({now, flight_time(now), seconds(now - created_ns_), k, std::move(text)});
}

control::Measurement OffboardBridge::measurement() const noexcept {
  control::Measurement y;
  y.x_W = state_.x_W;
  y.v_W = state_.v_W;
  y.euler = math::euler_from_quaternion(state_.q_WB);
  y.omega_B = state_.omega_B;
  return y;
}

// ---- receiving ----

void OffboardBridge::receive(std::int64_t now) {
  int read = 0;
  for (; read < kMaxDatagramsPerStep; ++read) {
    const UdpReceive r = io_->poll(rx_);
    if (!r.received) break;  // nothing more waiting (an empty datagram is received, size 0)
    if (!mavlink::admit_datagram(r, stats_)) continue;
    if (have_peer_ && !(r.from == peer_)) {
      ++stats_.foreign_address;
      continue;
    }
    // A datagram holds whole frames; a new parser state per datagram keeps one sender's garbage
    // from corrupting the next datagram.
    parser_.reset();
    bool locked_now = false;
    const std::size_t frames =
        parser_.feed(std::span<const std::uint8_t>(rx_.data(), r.size), [&](const Frame& f) {
          if (f.sysid != p_.target_sysid || f.compid != p_.target_compid) {
            ++stats_.foreign_system;
            return;
          }
          if (!have_peer_) {
            if (f.msgid != Heartbeat::kSpec.id) {
              ++stats_.before_vehicle;  // not yet known as the vehicle
              return;
            }
            have_peer_ = true;
            locked_now = true;
            peer_ = r.from;
          }
          ++stats_.frames;
          on_frame(f, now, r.rx_ns >= 0 ? r.rx_ns : now);
        });
    if (frames == 0) ++stats_.no_frame;
    if (locked_now) {
      event(BridgeEventKind::kVehicleFound, now,
            "vehicle " + std::to_string(p_.target_sysid) + "/" + std::to_string(p_.target_compid) +
                " at " + peer_.to_string());
    }
  }
  if (read == kMaxDatagramsPerStep) ++stats_.drain_limited;
}

void OffboardBridge::on_frame(const Frame& f, std::int64_t now, std::int64_t rx) {
  switch (f.msgid) {
    case Timesync::kSpec.id: {
      if (!p_.timesync) break;
      Timesync m;
      decode(f, m);
      if (const auto answer = timesync_.handle(m, f.sysid, f.compid, rx, now)) {
        if (!io_->send(sender_.pack(*answer))) ++stats_.send_errors;
      }
      break;
    }
    case Heartbeat::kSpec.id: {
      Heartbeat hb;
      decode(f, hb);
      offboard_ = is_offboard(hb);
      armed_ = is_armed(hb);
      break;
    }
    case CommandAck::kSpec.id: {
      CommandAck ack;
      decode(f, ack);
      if (ack.command == pending_cmd_ && ack.result == kMavResultAccepted) cmd_acked_ = true;
      if (ack.command == pending_cmd_ && ack.result != kMavResultAccepted) {
        last_refusal_ = std::string(command_name(ack.command)) + " " + std::to_string(ack.command) +
                        " refused: " + result_name(ack.result) + " (" + std::to_string(ack.result) +
                        ")";
        event(BridgeEventKind::kInfo, now, "command " + last_refusal_);
      }
      break;
    }
    case Odometry::kSpec.id: {
      Odometry m;
      decode(f, m);
      odometry_seen_ = true;
      VehicleState s;
      const StateStatus st = state_from_odometry(m, s);
      if (st == StateStatus::kNonFinite) {
        ++stats_.rejected_states;
        ctrl_->reset();
        event(BridgeEventKind::kNonFiniteState, now,
              "non-finite state: sample dropped, observer and integrators reset");
        break;
      }
      if (st != StateStatus::kOk) {
        ++stats_.rejected_states;
        break;
      }
      if (have_reset_counter_ && m.reset_counter != reset_counter_) {
        ctrl_->reset();
        event(BridgeEventKind::kEstimatorReset, now,
              "estimator reset (reset_counter " + std::to_string(reset_counter_) + " -> " +
                  std::to_string(m.reset_counter) + "): observer and integrators reset");
      }
      have_reset_counter_ = true;
      reset_counter_ = m.reset_counter;
      accept_state(s, now, rx,
                   m.time_usec > 0 ? static_cast<std::int64_t>(m.time_usec) * 1000 : -1);
      break;
    }
    case AttitudeQuaternion::kSpec.id:
      decode(f, att_);
      have_att_ = true;
      break;
    case LocalPositionNed::kSpec.id: {
      if (odometry_seen_ || !have_att_) break;  // ODOMETRY preferred when the vehicle sends both
      LocalPositionNed m;
      decode(f, m);
      VehicleState s;
      const StateStatus st = state_from_local_position(m, att_, s);
      if (st == StateStatus::kNonFinite) {
        ++stats_.rejected_states;
        ctrl_->reset();
        event(BridgeEventKind::kNonFiniteState, now,
              "non-finite state: sample dropped, observer and integrators reset");
      } else if (st == StateStatus::kOk) {
        accept_state(
            s, now, rx,
            m.time_boot_ms > 0 ? static_cast<std::int64_t>(m.time_boot_ms) * 1'000'000 : -1);
      } else {
        ++stats_.rejected_states;
      }
      break;
    }
    default:
      break;
  }
}

void OffboardBridge::accept_state(const VehicleState& s, std::int64_t now, std::int64_t rx,
                                  std::int64_t remote_ns) {
  if (remote_ns >= 0) {
    // Same stamp: a duplicate. Older: overtaken on the link (a jump back of more than a second is
    // the vehicle's clock starting again, and is taken).
    if (have_remote_ && remote_ns == state_remote_ns_) {
      ++duplicate_states_;
      return;
    }
    if (have_remote_ && remote_ns < state_remote_ns_ && state_remote_ns_ - remote_ns < kNsPerS) {
      ++reordered_states_;
      return;
    }
    have_remote_ = true;
    state_remote_ns_ = remote_ns;
  }
  ++stats_.states;
  state_ = s;
  state_ns_ = rx;  // arrival time: without TIMESYNC the vehicle's clock is not ours
  if (time_source_ == TimeSource::kTimesync && remote_ns >= 0) {
    const std::int64_t t = timesync_.local_from_remote_ns(remote_ns);
    constexpr std::int64_t kFutureToleranceNs = 2'000'000;
    if (t > rx + kFutureToleranceNs) {
      ++future_stamps_;
    } else {
      state_ns_ = std::min(t, rx);
    }
    if (mission_started_ && arrival_ages_.size() < arrival_ages_.capacity()) {
      arrival_ages_.push_back(static_cast<float>(seconds(rx - state_ns_)));
    }
  }
  have_state_ = true;
  if (mission_started_ && !finished()) watch_touchdown(s, now);
}

void OffboardBridge::choose_time_source(std::int64_t now) {
  if (time_source_chosen_) return;
  time_source_chosen_ = true;
  const mavlink::TimeSyncStats& st = timesync_.stats();
  if (p_.timesync && timesync_.synced()) {
    time_source_ = TimeSource::kTimesync;
    event(BridgeEventKind::kInfo, now,
          fmt("TIMESYNC: the vehicle's clock is %.6f s behind ours, round trip %.1f ms: state ages "
              "from its timestamps",
              static_cast<Scalar>(timesync_.offset_ns()) * 1e-9, timesync_.rtt_s() * 1e3) +
              (p_.predict ? ", states predicted to the command's effect" : ", no prediction"));
    return;
  }
  time_source_ = TimeSource::kArrival;
  std::string why = !p_.timesync ? "TIMESYNC off"
                    : st.answers == 0
                        ? "the vehicle did not answer TIMESYNC (" +
                              std::to_string(st.requests_sent) + " requests)"
                        : "too few usable TIMESYNC answers (" + std::to_string(st.samples) +
                              " of " + std::to_string(st.answers) + ")";
  event(BridgeEventKind::kInfo, now,
        why +
            ": state ages from arrival times (they leave out the vehicle's own latency and the "
            "link's), no prediction");
}

bool OffboardBridge::predicting() const noexcept {
  return p_.predict && time_source_ == TimeSource::kTimesync && history_.size() > 0 &&
         (phase_ == BridgePhase::kMission || phase_ == BridgePhase::kLanding);
}

std::int64_t OffboardBridge::command_delay_ns() const noexcept {
  const Scalar rtt = timesync_.rtt_s();
  if (!std::isfinite(rtt)) return 0;
  return ns(std::clamp(rtt / 2, 0.0, p_.state_timeout_s));
}

void OffboardBridge::watch_touchdown(const VehicleState& s, std::int64_t now) {
  const Scalar height = s.x_W.z() - p_.ground_z_m;
  if (height > kGroundContactHeightM) return;
  const Scalar vz = s.v_W.z();
  if (!ground_contact_ || vz < touchdown_vz_) {
    ground_contact_ = true;
    touchdown_t_ = flight_time(now);
    touchdown_z_ = s.x_W.z();
    touchdown_vz_ = vz;
  }
  if (!hard_touchdown_ && -vz > p_.hard_touchdown_mps) {
    hard_touchdown_ = true;
    touchdown_text_ =
        fmt("hard touchdown at t = %.2f s: descending at %.2f m/s %.2f m above the "
            "ground (limit %.2f m/s)",
            touchdown_t_, -vz, height, p_.hard_touchdown_mps);
    event(BridgeEventKind::kHardTouchdown, now, touchdown_text_);
  }
}

// ---- sending ----

void OffboardBridge::send_heartbeat(std::int64_t now) {
  Heartbeat hb;
  hb.type = kMavTypeOnboardController;
  hb.autopilot = kMavAutopilotInvalid;
  hb.system_status = kMavStateActive;
  hb.mavlink_version = 3;
  if (io_->send(sender_.pack(hb)))
    ++stats_.heartbeats_sent;
  else
    ++stats_.send_errors;
  last_hb_sent_ns_ = now;
}

void OffboardBridge::send_command(std::uint16_t command, float p1, float p2, std::int64_t now) {
  CommandLong c;
  c.command = command;
  c.param1 = p1;
  c.param2 = p2;
  c.target_system = p_.target_sysid;
  c.target_component = p_.target_compid;
  if (pending_cmd_ == command)
    c.confirmation = static_cast<std::uint8_t>(std::min(255, c.confirmation + 1));
  if (pending_cmd_ != command) cmd_acked_ = false;
  pending_cmd_ = command;
  if (io_->send(sender_.pack(c)))
    ++stats_.commands_sent;
  else
    ++stats_.send_errors;
  last_cmd_sent_ns_ = now;
}

void OffboardBridge::send_setpoint(const Vec3& omega_B, Scalar throttle, std::int64_t now) {
  // The last line of defence before the wire: never a non-finite value, thrust within [0, 1].
  Vec3 w = omega_B;
  if (!w.allFinite()) w = Vec3::Zero();
  if (!std::isfinite(throttle)) throttle = last_throttle_;
  throttle = std::clamp(throttle, 0.0, 1.0);
  last_throttle_ = throttle;
  last_rates_ = w;
  last_sp_ = rates_thrust_setpoint({w, throttle}, p_.target_sysid, p_.target_compid,
                                   static_cast<std::uint32_t>((now - created_ns_) / 1'000'000));
  if (io_->send(sender_.pack(last_sp_)))
    ++stats_.setpoints_sent;
  else
    ++stats_.send_errors;
}

void OffboardBridge::send_attitude_setpoint(const Quat& q_d, Scalar yaw_rate, Scalar throttle,
                                            std::int64_t now) {
  // As send_setpoint: never a non-finite value, thrust within [0, 1]; a bad attitude is level.
  Quat q = q_d;
  if (!q.coeffs().allFinite() || q.norm() < 1e-6) q = Quat::Identity();
  q.normalize();
  if (!std::isfinite(yaw_rate)) yaw_rate = 0.0;
  if (!std::isfinite(throttle)) throttle = last_throttle_;
  throttle = std::clamp(throttle, 0.0, 1.0);
  last_throttle_ = throttle;
  last_rates_ = Vec3::Zero();
  last_q_d_ = q;
  last_yaw_rate_ = yaw_rate;
  last_sp_ = attitude_thrust_setpoint({q, yaw_rate, throttle}, p_.target_sysid, p_.target_compid,
                                      static_cast<std::uint32_t>((now - created_ns_) / 1'000'000));
  if (io_->send(sender_.pack(last_sp_)))
    ++stats_.setpoints_sent;
  else
    ++stats_.send_errors;
}

void OffboardBridge::stream(const StepCommand& c, std::int64_t now) {
  control::SentCommand sent;
  if (mission_.attitude_setpoints) {
    Quat q = c.q_d;
    Scalar yaw_rate = c.yaw_rate;
    if (pilot_) {  // streamed as it was
      q = last_q_d_;
      yaw_rate = last_yaw_rate_;
    } else if (!c.attitude) {  // level, at the yaw it has (or had when the state was lost)
      const Scalar yaw = have_state_ ? math::euler_from_quaternion(state_.q_WB).z() : 0.0;
      q = math::quaternion_from_euler(Vec3(0, 0, yaw));
      yaw_rate = 0.0;
    }
    send_attitude_setpoint(q, yaw_rate, c.throttle, now);
    sent.attitude = true;
    sent.q_WB_d = last_q_d_;
    sent.yaw_rate = last_yaw_rate_;
  } else {
    send_setpoint(c.rates, c.throttle, now);
    sent.omega_B = last_rates_;
  }
  // For the prediction: the thrust in newtons before the mission's fault (the controller's f_th
  // when it is not clamped).
  sent.t_ns = now;
  sent.f_th_N = ctrl_->normalizer().to_newtons(last_throttle_) + c.f_loss;
  history_.push(sent);
}

// ---- the state machine ----

void OffboardBridge::request_land(const std::string& why) {
  const std::int64_t now = clock_->now_ns();
  if (finished()) return;
  if (phase_ < BridgePhase::kMission) {
    event(BridgeEventKind::kInterrupt, now,
          why + " before the mission: stopping (nothing to land)");
    not_flown_reason_ = "interrupted by the user (" + why + ") before the mission started";
    phase_ = BridgePhase::kFailed;
    return;
  }
  const Scalar t = flight_time(now);
  if (pilot_ && phase_ == BridgePhase::kMission) {
    event(BridgeEventKind::kInterrupt, now,
          why + ": the pilot has the vehicle, stopping (nothing to land)");
    cut_short("interrupted by the user (" + why + ")" +
                  fmt(" at t = %.1f s of %.1f s, while the pilot had the vehicle", t, duration_s_),
              true);
    phase_ = BridgePhase::kDone;
    return;
  }
  if (phase_ == BridgePhase::kMission || phase_ == BridgePhase::kBlindLanding) {
    event(BridgeEventKind::kInterrupt, now, why + ": land");
    cut_short(
        "interrupted by the user (" + why + ")" + fmt(" at t = %.1f s of %.1f s", t, duration_s_),
        true);
    if (phase_ == BridgePhase::kMission) start_land(now, "interrupt");
  }
}

void OffboardBridge::stop_now(const std::string& why) {
  const std::int64_t now = clock_->now_ns();
  stopped_at_once_ = true;
  event(BridgeEventKind::kInterrupt, now,
        why + ": stopping at once, not landing (PX4's offboard-loss failsafe takes over)");
  if (phase_ >= BridgePhase::kMission && phase_ != BridgePhase::kDone) {
    stop_note_ = "stopped at once by a second " + why +
                 fmt(" at t = %.1f s, not landed by fly", flight_time(now));
    cut_short(stop_note_, false);
  } else if (not_flown_reason_.empty()) {
    not_flown_reason_ = "stopped by " + why + " before the mission started";
  }
}

void OffboardBridge::cut_short(std::string why, bool by_user) {
  if (calibrating_) {  // during the calibration hover: the mission is not flown
    calibrating_ = false;
    control::HoverCalibrationResult r = settling_ ? *calibration_ : calibrator_->finish();
    settling_ = false;
    r.accepted = false;
    r.refusal = control::HoverRefusal::kInterrupted;
    r.detail = by_user ? "by the user" : "by a failsafe";
    calibration_ = r;
    if (not_flown_reason_.empty()) not_flown_reason_ = "during the hover calibration: " + why;
    return;
  }
  if (!mission_started_ || mission_completed_ || !cut_reason_.empty()) return;
  cut_reason_ = std::move(why);
  cut_by_user_ = by_user;
}

BridgeOutcome OffboardBridge::outcome() const {
  BridgeOutcome o;
  o.ground_contact = ground_contact_;
  o.touchdown_t_s = touchdown_t_;
  o.touchdown_z_m = touchdown_z_;
  o.touchdown_vz_mps = touchdown_vz_;
  o.stopped_at_once = stopped_at_once_;
  o.stop_note = stop_note_;
  if (!mission_started_) {
    o.status = MissionStatus::kNotFlown;
    o.failure = not_flown_reason_.empty() ? "the mission never started" : not_flown_reason_;
  } else if (hard_touchdown_) {
    o.status = MissionStatus::kCrashed;
    o.failure = touchdown_text_;
    if (!cut_reason_.empty()) o.failure += "; the mission was cut short: " + cut_reason_;
    if (!stop_note_.empty() && stop_note_ != cut_reason_) o.failure += "; then " + stop_note_;
  } else if (!cut_reason_.empty()) {
    o.status = MissionStatus::kAborted;
    o.failure = cut_reason_;
    if (!stop_note_.empty() && stop_note_ != cut_reason_) o.failure += "; then " + stop_note_;
    o.stopped_by_user = cut_by_user_;
  } else if (mission_completed_) {
    o.status = MissionStatus::kCompleted;
  } else {
    o.status = MissionStatus::kAborted;
    o.failure = fmt("the mission did not reach its end (%.1f s)", duration_s_);
  }
  return o;
}

void OffboardBridge::step() {
  const std::int64_t now = clock_->now_ns();
  receive(now);
  if (now - last_hb_sent_ns_ >= ns(p_.heartbeat_period_s)) send_heartbeat(now);
  if (p_.timesync && have_peer_ && timesync_.request_due(now)) {
    if (!io_->send(sender_.pack(timesync_.make_request(now, p_.target_sysid, p_.target_compid)))) {
      ++stats_.send_errors;
    }
  }
  if (phase_ < BridgePhase::kMission) {
    startup(now);
  } else if (!finished()) {
    fly(now);
  }
  last_step_ns_ = now;
}

void OffboardBridge::startup(std::int64_t now) {
  const Scalar in_phase = seconds(now - phase_since_ns_);
  if (seconds(now - created_ns_) > p_.startup_timeout_s) {
    const char* what = phase_ == BridgePhase::kConnecting ? "no vehicle (HEARTBEAT + state)"
                       : phase_ == BridgePhase::kArming   ? "vehicle not armed"
                                                          : "OFFBOARD not confirmed";
    std::string text =
        std::string("start-up failed: ") + what + fmt(" within %.1f s", p_.startup_timeout_s);
    if (phase_ != BridgePhase::kConnecting && !last_refusal_.empty())
      text += " (the vehicle answered: " + last_refusal_ + ")";
    not_flown_reason_ = text;
    event(BridgeEventKind::kStartupFailed, now, std::move(text));
    phase_ = BridgePhase::kFailed;
    return;
  }
  const control::TrajectoryPoint ref0 = traj_->sample(0.0);
  switch (phase_) {
    case BridgePhase::kConnecting:
      if (have_peer_ && have_state_) {
        phase_ = BridgePhase::kWarmup;
        phase_since_ns_ = now;
      }
      return;  // nothing is streamed before we know where the vehicle is
    case BridgePhase::kWarmup:
      if (in_phase > p_.setpoint_warmup_s) {
        const Scalar d = (state_.x_W - ref0.position).norm();
        if (d > p_.max_start_distance_m) {
          not_flown_reason_ =
              fmt("start-up refused: vehicle %.2f m from trajectory(0) (max %.2f m); bring it "
                  "closer first",
                  d, p_.max_start_distance_m);
          event(BridgeEventKind::kStartupFailed, now, not_flown_reason_);
          phase_ = BridgePhase::kFailed;
          return;
        }
        choose_time_source(now);
        phase_ = BridgePhase::kRequestOffboard;
        phase_since_ns_ = now;
        send_command(kMavCmdDoSetMode, 1.0F, static_cast<float>(kPx4MainModeOffboard), now);
        event(BridgeEventKind::kOffboardRequested, now, "DO_SET_MODE OFFBOARD sent");
      }
      break;
    case BridgePhase::kRequestOffboard:
      if (cmd_acked_ && offboard_) {
        event(BridgeEventKind::kOffboardConfirmed, now,
              "OFFBOARD confirmed (COMMAND_ACK + HEARTBEAT)");
        phase_ = BridgePhase::kArming;
        phase_since_ns_ = now;
        pending_cmd_ = 0;
        if (p_.arm && !armed_) {
          send_command(kMavCmdComponentArmDisarm, 1.0F, 0.0F, now);
          event(BridgeEventKind::kArmRequested, now, "arm sent (--arm)");
        } else if (!armed_) {
          event(BridgeEventKind::kInfo, now, "waiting for the pilot to arm (no --arm)");
        }
      } else if (seconds(now - last_cmd_sent_ns_) >= p_.command_retry_s) {
        send_command(kMavCmdDoSetMode, 1.0F, static_cast<float>(kPx4MainModeOffboard), now);
      }
      break;
    case BridgePhase::kArming:
      if (!offboard_) {
        // The pilot (or PX4) left OFFBOARD before the mission started: do not fight it.
        not_flown_reason_ = "vehicle left OFFBOARD during start-up";
        event(BridgeEventKind::kStartupFailed, now, not_flown_reason_);
        phase_ = BridgePhase::kFailed;
        return;
      }
      if (armed_ && (!p_.arm || cmd_acked_ || pending_cmd_ == 0)) {
        if (p_.arm || pending_cmd_ != 0) event(BridgeEventKind::kArmed, now, "armed");
        phase_ = BridgePhase::kMission;
        mission_t0_ns_ = now + ns(calib_s_);  // t = 0 after the calibration hover, if any
        phase_since_ns_ = now;
        offboard_seen_in_mission_ = true;
        ctrl_->reset();
        if (calib_s_ > 0.0) {
          calibrating_ = true;
          event(BridgeEventKind::kCalibration, now,
                fmt("hover calibration: %.1f s at trajectory(0) before the mission "
                    "(thrust.hover %.4f)",
                    calib_s_, mission_.controller.normalizer.hover_thrust));
        } else {
          mission_started_ = true;
          event(BridgeEventKind::kMissionStart, now,
                fmt("mission started: %.1f s of ", duration_s_) + mission_.name);
        }
        fly(now);
        return;
      }
      if (p_.arm && seconds(now - last_cmd_sent_ns_) >= p_.command_retry_s) {
        send_command(kMavCmdComponentArmDisarm, 1.0F, 0.0F, now);
      }
      break;
    default:
      break;
  }
  // Stream the controller's initial (hover) command: PX4 needs the stream before OFFBOARD.
  StepCommand hover;
  hover.throttle = ctrl_->command().thrust_norm;
  stream(hover, now);
}

// ---- one period of the mission or a landing ----

void OffboardBridge::fly(std::int64_t now) {
  Scalar t = flight_time(now);
  // The failsafe policy decides the phase.
  if (!watch_armed(now, t)) return;
  // The hover calibration's end, then the settling: each moves t = 0 (the mission's start).
  if (calibrating_ && !settling_ && t >= 0.0) {
    finish_calibration(now);
    t = flight_time(now);
  }
  if (settling_ && settle_step(now, t)) t = flight_time(now);
  watch_offboard(now, t);
  watch_state_age(now, t);
  watch_geofence(now, t);
  if (!watch_mission_end(now, t)) return;
  update_failsafe_bits();

  // The mission step: reference, then the command of the phase.
  StepCommand c;
  c.ref = reference(now, t, c.comp);
  // Every branch below sets the throttle; the initial value keeps it defined for a new branch.
  c.throttle = last_throttle_;  // NOLINT(clang-analyzer-deadcode.DeadStores)
  if (phase_ == BridgePhase::kBlindLanding) {
    c.throttle = blind_land_throttle(now);
  } else if (pilot_) {
    c.throttle = last_throttle_;  // streamed as it was; PX4 ignores it outside OFFBOARD
    c.rates = last_rates_;
  } else if (stale_) {
    hover_command(t, c);
  } else {
    controller_command(now, t, c);
    if (phase_ == BridgePhase::kLanding) landing_ramp(now, c);
  }

  stream(c, now);
  log_step(t, c.ref, last_throttle_, c.f_loss, c.fault_active, c.comp && !stale_, now);
}

// ---- failsafe policy ----

bool OffboardBridge::watch_armed(std::int64_t now, Scalar t) {
  // The vehicle disarmed (kill switch, PX4's land detector, a crash): there is nothing left to fly
  // or to land, whatever the mode now is (a simulator may already be back at the start in POSCTL).
  // During the mission that cuts it short; while coming down it means the vehicle is down.
  if (armed_) return true;
  if (phase_ == BridgePhase::kMission) {
    event(BridgeEventKind::kVehicleDisarmed, now, "vehicle disarmed during the mission: stopping");
    cut_short(fmt("vehicle disarmed at t = %.1f s of %.1f s (kill switch, landed or crashed)", t,
                  duration_s_),
              false);
  } else {
    event(BridgeEventKind::kLanded, now, "vehicle disarmed: landed");
  }
  phase_ = BridgePhase::kDone;
  send_setpoint(Vec3::Zero(), 0.0, now);  // the last word on the wire is zero thrust
  return false;
}

void OffboardBridge::watch_offboard(std::int64_t now, Scalar t) {
  // Pilot: leaving OFFBOARD freezes us; we never ask for the mode again.
  if (!offboard_ && !pilot_) {
    pilot_ = true;
    pilot_since_t_ = t;
    event(BridgeEventKind::kOffboardLost, now,
          "vehicle left OFFBOARD: controller frozen (integrators, observer), streaming continues, "
          "pilot has control");
  } else if (offboard_ && pilot_) {
    pilot_ = false;
    event(BridgeEventKind::kOffboardRegained, now, "back in OFFBOARD: controller resumes");
  }
}

void OffboardBridge::watch_state_age(std::int64_t now, Scalar t) {
  const Scalar age = have_state_ ? seconds(now - state_ns_) : kNoStateAgeS;
  // Not once the touchdown ramp runs: a vehicle on the ground that stops sending (powered off,
  // link gone) must not be given hover thrust again.
  const bool ramping = phase_ == BridgePhase::kLanding && land_ramp_;
  if (age > p_.state_timeout_s && !stale_ && !ramping) {
    stale_ = true;
    stale_since_ns_ = now;
    hold_position_ = have_state_ ? state_.x_W : hold_position_;
    hold_f_th_ = ctrl_->command().f_th_N;
    hold_throttle_ = ctrl_->normalizer().normalize(hold_f_th_);
    event(BridgeEventKind::kStateTimeout, now,
          fmt("state %.0f ms old (timeout %.0f ms): hover", age * 1e3, p_.state_timeout_s * 1e3));
  } else if (age <= p_.state_timeout_s && stale_) {
    stale_ = false;
    event(BridgeEventKind::kStateRecovered, now,
          fmt("state back after %.3f s", seconds(now - stale_since_ns_)));
    if (phase_ == BridgePhase::kBlindLanding) start_land(now, "state back during blind land");
  }
  if (stale_ && phase_ != BridgePhase::kBlindLanding &&
      seconds(now - stale_since_ns_) > p_.land_after_s) {
    start_blind_land(now, t);
  }
}

void OffboardBridge::watch_geofence(std::int64_t now, Scalar t) {
  if (!have_state_ || stale_ || !p_.geofence.enabled() || p_.geofence.contains(state_.x_W) ||
      phase_ != BridgePhase::kMission) {
    return;
  }
  failsafe_ |= kFailsafeGeofence;
  event(BridgeEventKind::kGeofence, now,
        fmt("outside the geofence at [%.2f, %.2f, %.2f] m: land", state_.x_W.x(), state_.x_W.y(),
            state_.x_W.z()));
  cut_short(fmt("outside the geofence at [%.2f, %.2f, %.2f] m", state_.x_W.x(), state_.x_W.y(),
                state_.x_W.z()) +
                fmt(" at t = %.1f s of %.1f s: landed", t, duration_s_),
            false);
  start_land(now, "geofence");
}

bool OffboardBridge::watch_mission_end(std::int64_t now, Scalar t) {
  if (phase_ != BridgePhase::kMission || t < duration_s_) return true;
  if (pilot_) {
    event(BridgeEventKind::kMissionComplete, now,
          fmt("mission over (%.1f s) while the pilot has the vehicle: not landing", duration_s_));
    cut_short(fmt("the pilot had the vehicle (not in OFFBOARD) from t = %.1f s to the end of the "
                  "mission (%.1f s): not flown by the controller, not landed by fly",
                  pilot_since_t_, duration_s_),
              false);
    phase_ = BridgePhase::kDone;  // the pilot has the vehicle: nothing for us to land
    return false;
  }
  event(BridgeEventKind::kMissionComplete, now, fmt("mission complete (%.1f s)", duration_s_));
  mission_completed_ = true;
  start_land(now, "end of mission");
  return true;
}

bool OffboardBridge::settle_step(std::int64_t now, Scalar t) {
  if (stale_ || phase_ != BridgePhase::kMission) return false;
  const control::Measurement y = measurement();
  const Scalar z0 = traj_->sample(0.0).position.z();
  const bool settled = settle_.update(y.x_W.z() - z0, y.v_W.z(), dt_);
  if (!settled && t < 0.0) return false;
  // The mission starts at this step.
  calibrating_ = settling_ = false;
  mission_t0_ns_ = now;
  calibration_->settled = settled;
  calibration_->settle_seconds = seconds(mission_t0_ns_ - settle_since_ns_);
  mission_started_ = true;
  event(BridgeEventKind::kMissionStart, now,
        fmt("mission started: %.1f s of ", duration_s_) + mission_.name +
            fmt(settled ? " (the altitude settled in %.2f s)"
                        : " (the altitude had not settled after %.2f s)",
                calibration_->settle_seconds));
  return true;
}

void OffboardBridge::finish_calibration(std::int64_t now) {
  calibrating_ = false;
  control::HoverCalibrationResult r = calibrator_->finish();
  if (r.accepted && !ctrl_->recalibrate_hover(r.hover_thrust)) {
    r.accepted = false;  // not reached: the estimate is in (0, 1)
    r.refusal = control::HoverRefusal::kOutOfRange;
  }
  r.settle_seconds = calib_s_;  // until it settles sooner (settle_step)
  calibration_ = r;
  if (r.accepted) {
    event(BridgeEventKind::kCalibration, now,
          fmt("hover calibration accepted: hover thrust %.4f (configured %.4f, %+.1f %%, median of "
              "%zu steps); observer reset; holding trajectory(0) until the altitude settles",
              r.hover_thrust, r.configured, 100.0 * r.deviation, r.samples));
    // Still at trajectory(0), for at most calib_s_ more: t runs up to 0 again.
    calibrating_ = true;
    settling_ = true;
    settle_since_ns_ = now;
    settle_.reset();
    mission_t0_ns_ = now + ns(calib_s_);
    return;
  }
  not_flown_reason_ = "hover calibration refused: " + control::refusal_text(r);
  event(BridgeEventKind::kCalibration, now, not_flown_reason_ + ": land");
  start_land(now, "hover calibration refused");
}

void OffboardBridge::update_failsafe_bits() noexcept {
  failsafe_ = static_cast<std::uint8_t>(
      (failsafe_ & (kFailsafeGeofence | kFailsafeThrustMargin)) |
      (stale_ ? kFailsafeStaleState : 0) |
      (phase_ == BridgePhase::kBlindLanding ? kFailsafeBlindLand : 0) |
      (pilot_ ? kFailsafePilot : 0) | (phase_ == BridgePhase::kLanding ? kFailsafeLand : 0));
}

// ---- the mission step ----

control::TrajectoryPoint OffboardBridge::reference(std::int64_t now, Scalar t, bool& comp) {
  comp = true;
  control::TrajectoryPoint ref;
  if (!stale_ && phase_ == BridgePhase::kMission && calibrating_) {
    const control::TrajectoryPoint p0 = traj_->sample(0.0);  // trajectory(0), at rest
    ref.position = p0.position;
    ref.yaw = p0.yaw;
  } else if (!stale_ && phase_ == BridgePhase::kMission) {
    // Predicting, the controller's state is the one of now + d: so is its reference.
    ref = traj_->sample(predicting() ? t + seconds(command_delay_ns()) : t);
    comp = mission_.compensation.active(t);
  } else if (!stale_ && phase_ == BridgePhase::kLanding) {
    ref = landing_reference(now);
  } else {  // hover on stale state, blind land: the last good position
    ref.position = hold_position_;
  }
  return ref;
}

void OffboardBridge::inject_fault(Scalar t, const control::Command& cmd, StepCommand& c) const {
  const fault::InjectedCommand inj = fault::inject_command_fault(
      mission_.fault, t, cmd, ctrl_->normalizer(), mission_.fault_mass_kg());
  c.throttle = inj.throttle;
  c.f_loss = inj.f_loss_N;
  c.fault_active = mission_.fault.active(t);
}

void OffboardBridge::hover_command(Scalar t, StepCommand& c) const {
  // Hover: the thrust the controller last computed, with the mission's fault still injected during
  // the mission (the fault is part of the experiment), zero body rates: PX4's rate loop holds the
  // attitude it has.
  if (phase_ == BridgePhase::kMission && !calibrating_) {
    control::Command hold = ctrl_->command();
    hold.f_th_N = hold_f_th_;
    inject_fault(t, hold, c);
  } else {
    c.throttle = hold_throttle_;
  }
}

void OffboardBridge::controller_command(std::int64_t now, Scalar t, StepCommand& c) {
  // Every period on the latest (held) state, as in `run`'s closed loop: the state comes at the
  // mocap rate (120 Hz), the controller runs at 200 Hz with its fixed step, so its time runs with
  // ours. A skipped deadline (overrun) counts as the periods it lasted.
  if (have_state_) {
    const auto periods = std::clamp<std::int64_t>(
        (now - last_step_ns_ + period_ns_ / 2) / period_ns_, 1, kMaxStepPeriods);
    const Scalar dt = dt_ * static_cast<Scalar>(periods);
    const control::Measurement y = measurement();
    if (predicting()) {
      // See "Time" at the top of the header: the controller on the state at now + d, the
      // observer on the sample with the thrust that acted at its instant.
      const std::int64_t d = command_delay_ns();
      control::PredictionRequest pr;
      pr.sample = y;
      pr.sample_ns = state_ns_;
      pr.until_ns = now + d;
      pr.command_delay_ns = d;
      // The loss held over the horizon: the observer's estimate f̂ (for the paper's design
      // alpha sig(e) + v1), not the v1 the controller compensates, which lags a changing loss.
      pr.f_loss_N = ctrl_->estimates_thrust_loss() ? ctrl_->command().f_loss_hat_N : 0.0;
      if (!std::isfinite(pr.f_loss_N)) pr.f_loss_N = 0.0;
      // The command in effect at the sample's instant: sent d before it (one sent at that very
      // nanosecond acts only after it).
      const control::SentCommand* then = history_.at(state_ns_ - d - 1);
      const control::Measurement y_pred =
          control::predict_state(mission_.controller.model, pr, history_);
      ctrl_->update(y, then->f_th_N, y_pred, c.ref, c.comp, dt);
      ++predicted_steps_;
    } else {
      ctrl_->update(y, c.ref, c.comp, dt);
    }
    if (calibrating_ && !settling_)
      calibrator_->add(t + calib_s_, ctrl_->command().f_th_N, ctrl_->compensated_loss_N());
  }
  const control::Command& cmd = ctrl_->command();
  c.rates = cmd.omega_d_B;
  if (mission_.attitude_setpoints) {
    // Phi_d as the controller computed it (ZYX, (2a)); the feed-forward is the reference's yaw
    // rate (control/reference/yaw_feed_forward.hpp): PX4 ignores omega_d's roll and pitch parts
    // with an attitude.
    c.attitude = true;
    c.q_d = math::quaternion_from_euler(cmd.euler_d);
    // Only across two consecutive controller periods of one phase (a hover, the pilot or a new
    // phase in between: no rate).
    const bool consecutive = ref_yaw_ns_ != 0 && ref_yaw_phase_ == phase_ &&
                             now - ref_yaw_ns_ <= period_ns_ * kMaxStepPeriods;
    c.yaw_rate = yaw_ff_.update(c.ref.yaw, seconds(now - ref_yaw_ns_), consecutive);
    ref_yaw_ns_ = now;
    ref_yaw_phase_ = phase_;
  }
  if (phase_ == BridgePhase::kMission && !calibrating_) {
    inject_fault(t, cmd, c);
    if (have_state_) monitor(now, t, c.fault_active);
  } else {
    c.throttle = ctrl_->normalizer().normalize(cmd.f_th_N);
  }
}

void OffboardBridge::monitor(std::int64_t now, Scalar t, bool fault_active) {
  const control::Command& cmd = ctrl_->command();
  if (alarm_) {
    const control::AlarmState& a = alarm_->update(cmd.f_loss_hat_N, dt_);
    log_.note_alarm(t, a.detected, a.cleared, a.size, fault_active);  // reserved in the constructor
    if (a.detected) {
      event(BridgeEventKind::kFaultDetected, now,
            fmt("fault detected: the loss rose by %.1f %% of the hover thrust (threshold %.1f %%)",
                100.0 * a.size, 100.0 * a.threshold));
    }
    if (a.cleared) {
      event(BridgeEventKind::kFaultCleared, now, "fault alarm cleared");
    }
  }
  if (!margin_ || margin_->triggered()) return;
  if (!margin_->update(ctrl_->watched_loss_N(), cmd.f_th_N, dt_)) return;
  log_.failsafe_time_s = t;
  log_.failsafe_reason = control::failsafe_reason_name(margin_->reason());
  failsafe_ |= kFailsafeThrustMargin;
  const std::string what = fmt("thrust margin %.2f of the hover thrust, below %.2f",
                               margin_->margin(), margin_->params().thrust_margin) +
                           " (" + log_.failsafe_reason + ")";
  event(BridgeEventKind::kThrustMargin, now, what + ": land");
  cut_short(what + fmt(" at t = %.1f s of %.1f s: landed", t, duration_s_), false);
  start_land(now, "thrust margin");
}

// ---- landing ----

void OffboardBridge::start_land(std::int64_t now, const char* why) {
  phase_ = BridgePhase::kLanding;
  phase_since_ns_ = land_start_ns_ = now;
  land_start_ = have_state_ ? state_.x_W : hold_position_;
  land_yaw_ = have_state_ ? math::euler_from_quaternion(state_.q_WB).z() : 0.0;
  land_ramp_ = false;
  land_ref_ = control::TrajectoryPoint{};
  land_ref_.position = land_start_;
  land_ref_.yaw = land_yaw_;
  land_last_ns_ = now;
  event(BridgeEventKind::kLanding, now,
        std::string("landing (") + why + ") from " +
            fmt("[%.2f, %.2f, %.2f] m", land_start_.x(), land_start_.y(), land_start_.z()));
}

control::TrajectoryPoint OffboardBridge::landing_reference(std::int64_t now) {
  // z_d moves at the descent speed of each period: the landing speed, or the thrust-margin
  // failsafe's stopping descent (faster while high, as fast as the thrust left can stop).
  const Scalar speed = margin_ && margin_->triggered() && have_state_
                           ? margin_->descent_speed(state_.x_W.z() - p_.ground_z_m)
                           : p_.land_speed_mps;
  control::descend(land_ref_, speed, p_.ground_z_m - kLandTargetBelowGroundM,
                   seconds(now - land_last_ns_));
  land_last_ns_ = now;
  return land_ref_;
}

void OffboardBridge::landing_ramp(std::int64_t now, StepCommand& c) {
  // (A disarm ends the landing in watch_armed().)
  const bool touched = have_state_ && state_.x_W.z() < p_.ground_z_m + kTouchdownHeightM;
  if (!land_ramp_ && (touched || seconds(now - land_start_ns_) > p_.land_timeout_s)) {
    land_ramp_ = true;
    land_ramp_ns_ = now;
    land_ramp_from_ = c.throttle;
    event(BridgeEventKind::kInfo, now,
          touched ? "touchdown: thrust ramp to 0" : "land timeout: thrust ramp to 0");
  }
  if (!land_ramp_) return;
  const Scalar tr = seconds(now - land_ramp_ns_);
  c.throttle = land_ramp_from_ * std::max(0.0, 1.0 - tr / kThrustRampS);
  c.rates = Vec3::Zero();
  c.attitude = false;  // level
  if (tr >= kThrustRampS) {
    if (p_.arm) send_command(kMavCmdComponentArmDisarm, 0.0F, 0.0F, now);
    event(BridgeEventKind::kLanded, now, "landed");
    phase_ = BridgePhase::kDone;
  }
}

void OffboardBridge::start_blind_land(std::int64_t now, Scalar t) {
  phase_ = BridgePhase::kBlindLanding;
  phase_since_ns_ = now;
  blind_descent_s_ = std::max(0.0, hold_position_.z() - p_.ground_z_m) / kBlindDescentMps;
  event(BridgeEventKind::kBlindLand, now,
        fmt("no state for %.2f s: blind land (open loop, about %.1f s)", seconds(now - state_ns_),
            blind_descent_s_ + (kBlindSettleS + kThrustRampS)));
  cut_short(fmt("state lost at t = %.1f s of %.1f s (no state for %.2f s): blind land", t,
                duration_s_, seconds(now - state_ns_)),
            false);
}

Scalar OffboardBridge::blind_land_throttle(std::int64_t now) {
  const Scalar tb = seconds(now - phase_since_ns_);
  Scalar throttle = 0.0;
  if (tb < kBlindSettleS) {
    throttle = kBlindSettleThrottle * hold_throttle_;
  } else if (tb < kBlindSettleS + blind_descent_s_) {
    throttle = hold_throttle_;
  } else {
    throttle = hold_throttle_ *
               std::max(0.0, 1.0 - (tb - kBlindSettleS - blind_descent_s_) / kThrustRampS);
  }
  if (tb >= kBlindSettleS + blind_descent_s_ + kThrustRampS) {
    event(BridgeEventKind::kLanded, now, "blind land finished (thrust 0)");
    phase_ = BridgePhase::kDone;
  }
  return throttle;
}

// ---- the log ----

void OffboardBridge::log_step(Scalar t, const control::TrajectoryPoint& ref, Scalar throttle,
                              Scalar f_loss, bool fault_active, bool comp, std::int64_t now) {
  if (log_.rows.size() == log_.rows.capacity()) return;  // never reallocate in the loop
  const control::Measurement y = measurement();
  // With time from TIMESYNC the state is paired with the trajectory at its own instant, so that
  // the logged error is the vehicle's at that instant, not the state's age times its speed.
  const control::TrajectoryPoint at_state =
      time_source_ == TimeSource::kTimesync && phase_ == BridgePhase::kMission && !calibrating_ &&
              !stale_ && have_state_
          ? traj_->sample(std::max(0.0, t - seconds(now - state_ns_)))
          : ref;
  log_.rows.push_back(record::make_log_row(t, y.x_W, y.v_W, y.euler, y.omega_B, at_state,
                                           ctrl_->command(), throttle, f_loss, fault_active, comp,
                                           alarm_ && alarm_->state().raised));
  BridgeRowExtra e;
  e.state_age_s = have_state_ ? seconds(now - state_ns_) : -1.0;
  e.failsafe = failsafe_;
  e.phase = static_cast<std::uint8_t>(phase_);
  e.offboard = offboard_ ? 1 : 0;
  extra_.push_back(e);
}

}  // namespace supertwist::bridge
