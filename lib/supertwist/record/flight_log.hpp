// One row per (logged) controller step, exactly the columns of docs/design.md's log.csv, in order.
// x..r are the TRUE plant state, e = x_true - x_d; f_th is the thrust the controller computed
// (before the fault), throttle the normalised collective thrust commanded after the fault,
// f_loss the true loss (never shown to the observer). Flags are stored as 0.0 / 1.0 so that every
// field is a double: a row has no padding (memcmp-comparable) and can be written generically.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string_view>
#include <vector>

#include "supertwist/math/types.hpp"

namespace supertwist::record {

struct LogRow {
  Scalar t = 0.0;                                  ///< [s]
  Scalar x = 0.0, y = 0.0, z = 0.0;                ///< True position [m]
  Scalar vx = 0.0, vy = 0.0, vz = 0.0;             ///< True velocity [m/s]
  Scalar phi = 0.0, theta = 0.0, psi = 0.0;        ///< True Euler angles (2a) [rad]
  Scalar p = 0.0, q = 0.0, r = 0.0;                ///< True body rates [rad/s]
  Scalar xd = 0.0, yd = 0.0, zd = 0.0;             ///< Reference x_d [m]
  Scalar ex = 0.0, ey = 0.0, ez = 0.0;             ///< x - x_d [m]
  Scalar f_th = 0.0;                               ///< Command::f_th_N, pre-fault [N]
  Scalar throttle = 0.0;                           ///< Normalised thrust after the fault [0, 1]
  Scalar f_loss = 0.0;                             ///< True loss [N]
  Scalar f_loss_hat = 0.0;                         ///< Observer estimate [N]
  Scalar dk_hat = 0.0;                             ///< Command::dk_hat
  Scalar e_v = 0.0;                                ///< Observer innovation [N]
  Scalar phi_d = 0.0, theta_d = 0.0, psi_d = 0.0;  ///< Phi_d [rad]
  Scalar p_d = 0.0, q_d = 0.0, r_d = 0.0;          ///< omega_d (14) [rad/s]
  Scalar fault_active = 0.0;                       ///< 1 while a fault window is open
  Scalar comp_active = 0.0;                        ///< 1 while compensation is on
  Scalar alarm = 0.0;  ///< 1 while the fault alarm is raised (control/fault_monitor.hpp)

  static constexpr std::size_t kColumnCount = 34;
  /// Column names, in order (docs/design.md).
  static constexpr std::array<std::string_view, kColumnCount> kColumns = {
      "t",           "x",      "y",          "z",
      "vx",          "vy",     "vz",         "phi",
      "theta",       "psi",    "p",          "q",
      "r",           "xd",     "yd",         "zd",
      "ex",          "ey",     "ez",         "f_th",
      "throttle",    "f_loss", "f_loss_hat", "dk_hat",
      "e_v",         "phi_d",  "theta_d",    "psi_d",
      "p_d",         "q_d",    "r_d",        "fault_active",
      "comp_active", "alarm"};
  static constexpr const std::array<std::string_view, kColumnCount>& column_names() noexcept {
    return kColumns;
  }
  /// Value of column i (0 <= i < kColumnCount), in the order of kColumns.
  // Through a table of members: indexing from &t past the first field (the former `(&t)[i]`) is
  // undefined behaviour, whatever the layout (cppcheck objectIndex).
  [[nodiscard]] Scalar value(std::size_t i) const noexcept { return this->*kMembers[i]; }
  [[nodiscard]] Scalar& value(std::size_t i) noexcept { return this->*kMembers[i]; }

 private:
  static constexpr std::array<Scalar LogRow::*, kColumnCount> kMembers = {
      &LogRow::t,           &LogRow::x,      &LogRow::y,          &LogRow::z,
      &LogRow::vx,          &LogRow::vy,     &LogRow::vz,         &LogRow::phi,
      &LogRow::theta,       &LogRow::psi,    &LogRow::p,          &LogRow::q,
      &LogRow::r,           &LogRow::xd,     &LogRow::yd,         &LogRow::zd,
      &LogRow::ex,          &LogRow::ey,     &LogRow::ez,         &LogRow::f_th,
      &LogRow::throttle,    &LogRow::f_loss, &LogRow::f_loss_hat, &LogRow::dk_hat,
      &LogRow::e_v,         &LogRow::phi_d,  &LogRow::theta_d,    &LogRow::psi_d,
      &LogRow::p_d,         &LogRow::q_d,    &LogRow::r_d,        &LogRow::fault_active,
      &LogRow::comp_active, &LogRow::alarm};
};

static_assert(sizeof(LogRow) == LogRow::kColumnCount * sizeof(Scalar),
              "LogRow must be 34 packed doubles");

/// Receives rows as a flight produces them (experiment::ClosedLoop hands every logged row, or every
/// controller step's row, to one), so that a flight of any length needs no memory for its log.
/// Called from inside the control step: an implementation must not throw and should not allocate
/// (buffer, and report a failure after the flight).
class LogSink {
 public:
  virtual ~LogSink() = default;
  virtual void on_row(const LogRow& row) noexcept = 0;

 protected:
  LogSink() = default;
  LogSink(const LogSink&) = default;
  LogSink& operator=(const LogSink&) = default;
};

/// One detection of the fault alarm.
struct AlarmEvent {
  Scalar time_s = 0.0;  ///< When it was raised [s].
  Scalar size = 0.0;    ///< The change of the loss it detected, a fraction of the hover thrust [-].
  bool false_alarm = false;  ///< No fault (scheduled or per motor) was active then.
  Scalar cleared_s = std::numeric_limits<Scalar>::quiet_NaN();  ///< When it cleared; NaN: never.
};

struct FlightLog {
  /// One per logged controller step (empty when the rows went to a LogSink instead).
  std::vector<LogRow> rows;
  bool crashed = false;
  Scalar crash_time_s = 0.0;  ///< Time of the crash [s] when crashed.
  /// "hit the ground" (a touchdown too fast or too tilted to be a landing), "tipped over (tilt >
  /// 90 deg)", "non-finite state".
  const char* crash_reason = "";
  Scalar crash_z_m = 0.0;     ///< Position z at the crash [m] (NaN for a non-finite state).
  Scalar crash_vz_mps = 0.0;  ///< Vertical velocity at the crash [m/s] (NaN likewise).
  /// The flight ended on a landing: the vehicle came down on the ground softly enough to rest.
  bool landed = false;
  /// The touchdown that ended the flight, a landing or the hard touchdown of a "hit the ground"
  /// crash: its time [s], vertical speed downwards [m/s] and tilt [rad]; NaN when neither.
  Scalar touchdown_time_s = std::numeric_limits<Scalar>::quiet_NaN();
  Scalar touchdown_speed_mps = std::numeric_limits<Scalar>::quiet_NaN();
  Scalar touchdown_tilt_rad = std::numeric_limits<Scalar>::quiet_NaN();
  /// The fault alarm's detections (control/fault_monitor.hpp), in time order: at most
  /// kMaxAlarmEvents are kept (room reserved before the flight: recording one never allocates);
  /// alarm_detections counts them all.
  std::vector<AlarmEvent> alarm_events;
  /// The alarm and the failsafe watched the flight (a controller with a thrust-loss observer);
  /// alarm_enabled, failsafe_enabled: as configured.
  bool monitored = false;
  bool alarm_enabled = false;
  bool failsafe_enabled = false;
  std::size_t alarm_detections = 0;
  std::size_t alarm_false_alarms = 0;  ///< Of alarm_detections, those while no fault was active
  static constexpr std::size_t kMaxAlarmEvents = 1000;
  /// The thrust-margin failsafe: when it triggered [s] (NaN: it did not) and why
  /// ("thrust_margin", "hover_out_of_reach"; "" when it did not).
  Scalar failsafe_time_s = std::numeric_limits<Scalar>::quiet_NaN();
  const char* failsafe_reason = "";

  /// Records what the fault alarm did at t: a detection of `size` (a false alarm unless a fault
  /// was active), and/or its clearing (of the last detection kept). Allocation-free as long as
  /// alarm_events has kMaxAlarmEvents reserved.
  void note_alarm(Scalar t, bool detected, bool cleared, Scalar size, bool fault_active) noexcept {
    if (detected) {
      ++alarm_detections;
      if (!fault_active) ++alarm_false_alarms;
      if (alarm_events.size() < kMaxAlarmEvents && alarm_events.size() < alarm_events.capacity()) {
        AlarmEvent e;
        e.time_s = t;
        e.size = size;
        e.false_alarm = !fault_active;
        alarm_events.push_back(e);
      }
    }
    if (cleared && !alarm_events.empty() && std::isnan(alarm_events.back().cleared_s))
      alarm_events.back().cleared_s = t;
  }
};

}  // namespace supertwist::record
