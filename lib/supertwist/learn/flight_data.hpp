// A recorded flight as the observer and the identification need it: the measured state, the
// normalised thrust the autopilot was commanded, when the vehicle was airborne and, where the log
// has them, PX4's hover thrust estimate and configured hover thrust. Read from a PX4 ULog
// (load_ulog) or from a log.csv written by `supertwist run` or `fly` (load_log_csv).
//
// Frames are ours (docs/design.md, "Frames and units"): world ENU, body FLU, ZYX Euler angles of
// the paper's (2a). A ULog's NED/FRD topics go through mavlink/frame_conversion.hpp.
//
// Times are seconds from the start of the log (a ULog's header timestamp; log.csv's t). Every
// sample keeps two times: when it was measured (`sample_s`, the topic's timestamp_sample where the
// log has one) and when it was published (`arrival_s`, its timestamp): a replay uses a sample only
// once it has arrived and knows its age.
#pragma once

#include <cmath>
#include <cstddef>
#include <istream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "supertwist/math/types.hpp"

namespace supertwist::learn {

/// A log that cannot be used: a topic or column it needs is missing, or it holds no multicopter
/// flight. what() is one line naming what is missing (the CLI exits 2 with it).
class DataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Samples of one signal in arrival order.
template <class T>
struct Samples {
  std::vector<Scalar> arrival_s;  ///< when it was published [s]
  std::vector<Scalar> sample_s;   ///< when it was measured [s] (= arrival_s when not logged)
  std::vector<T> value;
  [[nodiscard]] std::size_t size() const noexcept { return value.size(); }
  [[nodiscard]] bool empty() const noexcept { return value.empty(); }
  void push(Scalar arrival, Scalar sample, const T& v) {
    arrival_s.push_back(arrival);
    sample_s.push_back(sample);
    value.push_back(v);
  }
};

/// One airborne part of the log [s]: from takeoff (landed -> airborne) to touchdown.
struct Interval {
  Scalar start_s = 0.0;
  Scalar end_s = 0.0;
  /// It starts on the ground (a takeoff), not with the vehicle already flying (a log.csv, or a
  /// ULog whose logging started in the air).
  bool from_ground = true;
  [[nodiscard]] Scalar length() const noexcept { return end_s - start_s; }
};

/// Within one airborne interval, queried in time order: is the vehicle clear of the ground? For
/// an interval that starts with a takeoff, it is when at least `min_height` above the takeoff
/// point (the first position given), from `settle_s` after it first got that high, up to
/// `before_landing_s` before touchdown: a land detector reports the takeoff while the motors
/// still spool up and the ground carries part of the weight. An interval that starts in the air
/// is clear throughout. The replay's near-hover window and the identification's samples share it.
class GroundClearance {
 public:
  GroundClearance(const Interval& air, Scalar min_height, Scalar settle_s,
                  Scalar before_landing_s) noexcept
      : air_(air),
        min_height_(min_height),
        settle_s_(settle_s),
        before_landing_s_(before_landing_s) {}
  /// At time t, the vehicle at height z [m] (ENU).
  bool clear(Scalar t, Scalar z) noexcept {
    if (!air_.from_ground) return true;
    if (std::isnan(z0_)) z0_ = z;
    height_ = z - z0_;
    if (std::isnan(rose_at_) && height_ >= min_height_) rose_at_ = t;
    return !std::isnan(rose_at_) && t >= rose_at_ + settle_s_ && height_ >= min_height_ &&
           t <= air_.end_s - before_landing_s_;
  }
  /// Above the takeoff point at the last clear() [m]; NaN for an interval that starts in the air.
  [[nodiscard]] Scalar height() const noexcept { return height_; }

 private:
  static constexpr Scalar kNaN = std::numeric_limits<Scalar>::quiet_NaN();
  Interval air_;
  Scalar min_height_, settle_s_, before_landing_s_;
  Scalar z0_ = kNaN, rose_at_ = kNaN, height_ = kNaN;
};

/// Queried in time order: is t inside one of `intervals` (in time order, e.g.
/// FlightData::injected_fault) or within `margin_s` after its end?
class IntervalWalk {
 public:
  explicit IntervalWalk(const std::vector<Interval>& intervals, Scalar margin_s = 0.0) noexcept
      : intervals_(&intervals), margin_s_(margin_s) {}
  bool inside(Scalar t) noexcept {
    while (next_ < intervals_->size() && (*intervals_)[next_].end_s + margin_s_ < t) ++next_;
    return next_ < intervals_->size() && (*intervals_)[next_].start_s <= t;
  }

 private:
  const std::vector<Interval>* intervals_;
  Scalar margin_s_;
  std::size_t next_ = 0;  // the first interval not yet over
};

struct FlightData {
  std::string source;  ///< the file read
  std::string format;  ///< "ulog" or "log.csv"
  Scalar end_s = 0.0;  ///< last time in the log [s]

  Samples<Vec3> position_W;  ///< [m], ENU
  Samples<Vec3> velocity_W;  ///< [m/s], ENU (the same samples as position_W)
  Samples<Vec3> euler;       ///< Phi [rad]
  Samples<Vec3> omega_B;     ///< body rates [rad/s], FLU
  /// Normalised collective thrust commanded [0, 1] (up positive), what the autopilot's mixer got
  /// before any fault this project injected.
  Samples<Scalar> thrust;
  std::vector<Interval> airborne;  ///< in time order, never overlapping
  /// Where this project injected a fault (a log.csv's fault_active): the observer sees the loss,
  /// but it is not the vehicle's, so the hover thrust is not estimated there. In time order.
  std::vector<Interval> injected_fault;
  /// PX4's hover thrust estimate (topic hover_thrust_estimate, valid messages only); empty when not
  /// logged.
  Samples<Scalar> px4_hover;
  /// The hover thrust the autopilot or the controller was configured with (MPC_THR_HOVER, or the
  /// run's thrust.hover) and where it came from; empty when the log does not say.
  std::optional<Scalar> configured_hover;
  std::string configured_hover_from;
  /// Where each signal came from ("velocity: vehicle_local_position.vx,vy,vz", ...), in order.
  std::vector<std::string> sources;
};

/// Reads a PX4 ULog: vehicle_local_position (x, y, z, vx, vy, vz), vehicle_attitude (q), body
/// rates from vehicle_angular_velocity (older logs: vehicle_attitude's rollspeed, pitchspeed,
/// yawspeed), thrust from vehicle_thrust_setpoint (older: vehicle_rates_setpoint.thrust_body or
/// .thrust, then actuator_controls_0 control[3]), vehicle_land_detected (landed), and
/// hover_thrust_estimate and MPC_THR_HOVER where logged. Throws DataError naming what is missing,
/// or that the log holds no multicopter flight (not a rotary-wing vehicle, never airborne);
/// ulog::ParseError for a malformed log. A truncated log is read to its last whole message and
/// `warning` (when given) receives the reader's warning.
FlightData load_ulog(const std::string& path, std::string* warning = nullptr);
/// The same from a seekable stream (read three times from its start); `path` names it in errors.
FlightData load_ulog(std::istream& in, const std::string& path, std::string* warning = nullptr);

/// Reads a log.csv of `run` or `fly` (docs/design.md's columns). Its state columns are the flown
/// state; its thrust is the controller's f_th before any injected fault, normalised with
/// `hover_thrust`, `min_thrust` and `max_thrust` and the model's M g (the run's scenario.yaml).
/// A `run` log is airborne throughout; a `fly` log while its `phase` is the mission (4), and its
/// `state_age` dates each state sample. Throws DataError naming a missing column or a malformed
/// line ("FILE:LINE: ...").
struct LogCsvThrust {
  Scalar hover_thrust = 0.0;
  Scalar min_thrust = 0.0;
  Scalar max_thrust = 1.0;
  Scalar weight_N = 0.0;  ///< M g of the controller's model [N]
};
FlightData load_log_csv(const std::string& path, const LogCsvThrust& thrust);

}  // namespace supertwist::learn
