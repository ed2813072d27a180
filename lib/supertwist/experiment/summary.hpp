// Metrics of one flight, as written to summary.json (docs/design.md contract):
//   phases[]: t0, t1, rms_ez, rms_e, max_abs_ez over the controller steps with t0 <= t < t1 (every
//             step, not only the logged ones; null errors and samples = 0 for a phase that was not
//             flown, e.g. after a crash);
//   observer.faults[]: one window per fault onset (the uniform fault, then each per-motor fault):
//     start, end, ramp the fault's window and onset ramp [s];
//     fault_size      the median |f_loss| on the profile's plateau [N];
//     onset           "abrupt" when the onset is faster than the observer's beta
//                     (fault_size / ramp > beta [N/s]: Assumption 1 of the paper, |df_loss/dt| <=
//                     f̄1 < beta, does not hold while the fault comes on, so the estimate must catch
//                     up), otherwise "gradual" (the observer can follow the onset as it happens);
//     horizon         the end of the interval over which an abrupt window's estimate must stay in
//                     the band: the next event after the onset, the start of the fault's removal
//                     (end - ramp) or a switch of the compensation (a thrust step the motors lag);
//     convergence_time abrupt: t_c - onset [s], where t_c is the first instant from which the
//                     0.25 s trailing mean of f_loss - f̂_loss stays within ±5 % of fault_size up to
//                     the horizon, provided the band is then held for at least as long as it took
//                     to get there, and for at least kMinHold = 2 s (held_long_enough(): a band
//                     entered 12.8 s after onset and held 2.2 s up to the horizon, as the noisy
//                     0.25 s mean does by chance, is not convergence); null when that never
//                     happens ("not converged"). gradual: null,
//                     convergence is not defined (the estimate tracks the fault from the start; the
//                     band around a loss of ~0 is held trivially);
//     accuracy_end    end of the accuracy interval [s]: the window's end, or where an abrupt
//                     removal (fault_size / ramp > beta) begins -- no observer of these gains can
//                     follow that;
//     rms_error       RMS of f_loss - f̂_loss [N]: abrupt, from onset + convergence_time to
//                     accuracy_end (null when not converged); gradual, over the whole accuracy
//                     interval (onset to accuracy_end);
//   observer: convergence_time  the worst over the abrupt windows (null if one of them did not
//                               converge, or there is no abrupt window);
//             converged         every abrupt window converged (true/false); null when there are
//                               only gradual windows (or no fault);
//             rms_error         RMS over every window's rms_error interval (null if one is null);
//             rms_error_ratio   rms_error / the largest fault_size;
//             rms_error_whole_window  RMS over the whole fault windows (onset to end), defined
//                               whether or not the estimate converged;
//   fault_response[]: one entry per fault window (the uniform fault, then each per-motor fault),
//     for every controller (cascaded-pid included: it needs no observer):
//     start, removal  the fault's onset and the start of its removal (end - ramp) [s]; removal is
//                     null when the fault lasts to the end of the flight (end = duration);
//     max_abs_ez_after_onset    max |z - z_d| over the controller steps with
//                     start <= t < start + kResponseWindow (5 s) [m];
//     max_abs_ez_after_removal  the same from the start of the removal [m];
//                     each null when the flight ends (or crashes) before its 5 s are over, and the
//                     latter when there is no removal;
//   status: "completed" (the whole mission was flown), "crashed" (the simulated vehicle hit the
//           ground, tipped over or diverged: see crash), "landed" (the simulated vehicle came
//           down on the ground gently enough to rest there, before the mission's end: see
//           landing), "not_flown" (a real vehicle never took off under our control: see failure)
//           or "aborted" (the mission was cut short: a failsafe or an interrupt ended it early;
//           see failure); complete = (status == completed);
//   crash: null, or {time [s], reason, z [m], vz [m/s], impact_speed [m/s], tilt_deg [deg]}: when
//          and why the flight ended early and where the vehicle was (the last log row is at the
//          crash instant). The ground is the plane z = ground.height (0: the paper's frame, z up):
//          "hit the ground" means the vehicle came down through it faster or more tilted than a
//          landing allows (ground.max_landing_speed, ground.max_landing_tilt_deg), at the vertical
//          speed impact_speed and the tilt tilt_deg (both null for the other reasons);
//   landing: null, or {time [s], speed [m/s], tilt_deg [deg]}: the touchdown that ended a landed
//          flight;
//   alarm: null (a controller without a thrust-loss observer, or alarm.enabled false), or
//          {first_detection_s, detection_delay_s, false_alarms, detection_count, detections:
//          [{time, size, false_alarm, cleared}]} (control/fault_monitor.hpp): size is the change of
//          the loss it detected, a fraction of the hover thrust M g; a false alarm is a detection
//          while no fault (the uniform one or a per-motor one) is active; detection_delay_s is the
//          first detection at or after the first fault's onset, minus the onset (null: no fault, or
//          not detected); detection_count counts them all, detections lists the first 1000;
//   failsafe: null (no observer), or {enabled, triggered_s, reason, touchdown_speed}: when the
//          thrust-margin failsafe triggered, why ("thrust_margin", "hover_out_of_reach"), and the
//          vertical speed of the touchdown that followed (all null when it did not trigger);
//   battery: present only with battery.enabled: {charge_start, charge_end, used_mAh, voltage_end,
//          thrust_ratio_end, px4_scale_end} (sim/battery.hpp);
//   calibration: present only when thrust.calibrate_hover > 0 (control/hover_calibration.hpp):
//          {hover_thrust (the median estimate; null: none), configured (thrust.hover), seconds
//          (the hover as flown), accepted, deviation ((hover_thrust - configured) / configured),
//          samples (steps of the median), max_deviation (0.3), reason (null when accepted)}; a
//          refused calibration is status "not_flown" with the reason in failure. Rows before the
//          mission (t < 0, as fly logs the calibration hover) are ignored by every metric;
//   and the flight's rows and timing (wall time, real-time factor).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "supertwist/control/hover_calibration.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/record/flight_log.hpp"

namespace supertwist::experiment {

struct PhaseMetrics {
  Scalar t0 = 0.0, t1 = 0.0;  ///< [s]
  Scalar rms_ez = 0.0;  ///< RMS of z - z_d [m] (meaningless, and null in JSON, when samples == 0)
  Scalar rms_e = 0.0;   ///< RMS of |x - x_d| [m]
  Scalar max_abs_ez = 0.0;  ///< max |z - z_d| [m]
  /// Controller steps in [t0, t1) (every step, whatever the log's decimation); 0: nothing was
  /// flown in the phase.
  std::size_t samples = 0;
};

/// How fast a fault came on, relative to what the observer can follow (see the top of the file).
enum class OnsetKind { kAbrupt, kGradual };
/// "abrupt", "gradual".
const char* to_string(OnsetKind k) noexcept;

/// An abrupt window converged only if the band holds for at least this long before the horizon [s].
inline constexpr Scalar kMinHold = 2.0;
/// Convergence after `to_converge` seconds counts when the band is then held for `held` seconds:
/// at least kMinHold, and at least as long as it took to converge.
[[nodiscard]] inline bool held_long_enough(Scalar to_converge, Scalar held) noexcept {
  return held >= kMinHold && held >= to_converge;
}

/// The interval after a fault's onset and after its removal over which max |e_z| is taken [s].
inline constexpr Scalar kResponseWindow = 5.0;

/// Height error after a fault comes on and after it goes (see fault_response at the top).
struct FaultResponseMetrics {
  Scalar onset = 0.0;             ///< [s]
  std::optional<Scalar> removal;  ///< Start of the removal, end - ramp [s]; empty: none
  std::optional<Scalar> max_abs_ez_after_onset;    ///< [m]; empty: flight ended first
  std::optional<Scalar> max_abs_ez_after_removal;  ///< [m]; empty: no removal, or ended first
};

struct FaultWindowMetrics {
  Scalar onset = 0.0, end = 0.0;  ///< Window [s]
  Scalar ramp = 0.0;              ///< Onset ramp of the profile [s]
  OnsetKind onset_kind = OnsetKind::kAbrupt;
  Scalar horizon = 0.0;  ///< End of the convergence interval [s] (see the top of the file)
  Scalar rms_end = 0.0;  ///< End of the accuracy interval [s] (see rms_error)
  Scalar size_N = 0.0;   ///< Median |f_loss| on the profile's plateau [N]; 0: not reached
  /// [s] after onset; abrupt windows only, empty when the estimate did not converge (and always
  /// empty for a gradual window: convergence is not defined there).
  std::optional<Scalar> convergence_time;
  /// [N] abrupt: after convergence (empty when not converged); gradual: the whole accuracy
  /// interval.
  std::optional<Scalar> rms_error_N;
};

struct ObserverMetrics {
  std::vector<FaultWindowMetrics> windows;  ///< One per fault onset (uniform + per motor).
  /// Worst convergence time over the abrupt windows [s]; empty if one did not converge or none is
  /// abrupt.
  std::optional<Scalar> convergence_time;
  std::optional<Scalar>
      rms_error_N;  ///< RMS of f_loss - f̂_loss over every window's accuracy interval.
  std::optional<Scalar> rms_error_ratio;  ///< rms_error / the largest window size.
  std::optional<Scalar>
      rms_error_window_N;  ///< RMS over the whole fault windows (converged or not).
  /// Every abrupt window converged; empty when there is no abrupt window.
  std::optional<bool> converged;
  [[nodiscard]] bool has_abrupt() const noexcept { return converged.has_value(); }
};

/// Why and where a simulated flight ended early.
struct CrashInfo {
  Scalar time_s = 0.0;  ///< [s]
  std::string reason;   ///< "hit the ground", "non-finite state", "tipped over (tilt > 90 deg)"
  Scalar z_m = 0.0;     ///< Position z at the crash [m] (paper frame, z up; the ground is z = 0)
  Scalar vz_mps = 0.0;  ///< Vertical speed at the crash [m/s] (negative: falling)
  /// A hard touchdown's vertical speed downwards [m/s] and tilt [rad] (empty for other reasons;
  /// fly's hard touchdown has the speed the vehicle's state showed, no tilt).
  std::optional<Scalar> impact_speed_mps;
  std::optional<Scalar> impact_tilt_rad;
};

/// The touchdown of a flight that landed.
struct LandingInfo {
  Scalar time_s = 0.0;     ///< [s]
  Scalar speed_mps = 0.0;  ///< Vertical speed downwards [m/s]
  Scalar tilt_rad = 0.0;   ///< [rad]
};

/// The battery at the end of a flight that has one (sim/battery.hpp).
struct BatteryReport {
  Scalar charge_start = 1.0;  ///< State of charge at t = 0 [-]
  Scalar charge_end = 1.0;    ///< [-]
  Scalar used_mAh = 0.0;
  Scalar voltage_end = 0.0;       ///< Pack, under load [V]
  Scalar thrust_ratio_end = 1.0;  ///< What is left of the motors' full-throttle thrust [-]
  Scalar px4_scale_end = 1.0;     ///< PX4's battery scale (1 without compensation)
};

/// The fault alarm over a flight (control/fault_monitor.hpp; see the top of the file).
struct AlarmReport {
  std::optional<Scalar> first_detection_s;  ///< The first detection [s]; empty: none.
  /// The first detection that was not a false alarm, after the first fault's onset, minus that
  /// onset [s]; empty without a fault, or when it was not detected.
  std::optional<Scalar> detection_delay_s;
  std::size_t false_alarms = 0;  ///< Detections while no fault was active.
  std::size_t detections = 0;    ///< All of them (events keeps the first kMaxAlarmEvents).
  std::vector<record::AlarmEvent> events;
};

/// The thrust-margin failsafe over a flight.
struct FailsafeReport {
  bool enabled = true;
  std::optional<Scalar> triggered_s;  ///< When it triggered [s]; empty: it did not.
  std::string reason;  ///< "thrust_margin", "hover_out_of_reach"; empty when it did not.
  /// The touchdown's vertical speed after it triggered (a landing or a hard touchdown) [m/s].
  std::optional<Scalar> touchdown_speed_mps;
};

/// How a flight ended (summary.json "status").
enum class FlightStatus { kCompleted, kCrashed, kNotFlown, kAborted, kLanded };
/// "completed", "crashed", "not_flown", "aborted", "landed".
const char* to_string(FlightStatus s) noexcept;

struct Summary {
  std::string scenario;
  Scalar duration = 0.0;
  std::size_t rows = 0;    ///< Rows in log.csv.
  std::size_t steps = 0;   ///< Controller steps the metrics were computed from (not in the JSON).
  Scalar max_abs_e = 0.0;  ///< max |x - x_d| over every step [m] (campaigns; not in the JSON).
  FlightStatus status = FlightStatus::kCompleted;
  std::string failure;  ///< Why the mission did not fly or was cut short (kNotFlown, kAborted).
  std::optional<CrashInfo> crash;        ///< Set exactly when status == kCrashed.
  std::optional<LandingInfo> landing;    ///< Set exactly when status == kLanded.
  std::optional<BatteryReport> battery;  ///< With battery.enabled (summary.json only then).
  /// With a controller that has a thrust-loss observer (else null in the JSON); the alarm's only
  /// when alarm.enabled.
  std::optional<AlarmReport> alarm;
  std::optional<FailsafeReport> failsafe;
  /// The hover calibration before the mission (thrust.calibrate_hover > 0); empty when off.
  std::optional<control::HoverCalibrationResult> calibration;
  std::vector<PhaseMetrics> phases;
  ObserverMetrics observer;
  std::vector<FaultResponseMetrics> fault_response;  ///< One per fault window (any controller)
  Scalar wall_time_s = 0.0;
  Scalar real_time_factor = 0.0;
  [[nodiscard]] bool crashed() const noexcept { return crash.has_value(); }
};

/// The metrics of one flight, computed as it flies: fed every controller step's row in time order
/// (experiment::ClosedLoop::set_step_sink), whatever the log's decimation, so that a phase or a
/// fault window shorter than a log interval is still measured. Memory: the phases are sums; each
/// fault window keeps 24 bytes per controller step inside it (the estimate error and |f_loss| on
/// the plateau: the fault's size is their median, and the convergence instant is found looking
/// back from the horizon once that size is known), reserved up front; nothing outside the windows.
/// The numbers are those of the whole-log computation, to the bit (the same sums in the same
/// order).
class SummaryBuilder final : public record::LogSink {
 public:
  /// `s` must outlive the builder.
  explicit SummaryBuilder(const Scenario& s);
  /// One controller step's row (or the crash row). Never throws; an allocation failure inside is
  /// reported by finish().
  void on_row(const record::LogRow& row) noexcept override;
  /// The summary: the crash fields of `flight` (its rows are not read), `logged_rows` rows in
  /// log.csv. Throws std::runtime_error if the metrics ran out of memory.
  [[nodiscard]] Summary finish(const record::FlightLog& flight, std::size_t logged_rows) const;

 private:
  struct Step {
    Scalar t, e;  ///< [s], f_loss - f̂_loss [N]
  };
  struct PhaseAcc {
    PhaseAcc(Scalar t0, Scalar t1) { m.t0 = t0, m.t1 = t1; }
    PhaseMetrics m;
    Scalar sz = 0.0, se = 0.0;
  };
  struct Window {
    const fault::Profile* profile = nullptr;
    Scalar planned = 0.0;  ///< The size as planned [N] (onset kind when the plateau is not reached)
    Scalar horizon = 0.0;
    /// The steps in [start, end), after the ones just before start that the first trailing mean
    /// reaches back to.
    std::vector<Step> steps;
    std::vector<Scalar> plateau;  ///< |f_loss| on the plateau [N]
    void accumulate(Scalar from, Scalar to, Scalar& sq, std::size_t& n) const;
  };
  [[nodiscard]] FaultWindowMetrics window_metrics(const Window& w) const;
  /// max |e_z| over [onset, onset + 5 s) and [removal, removal + 5 s) of one fault window.
  struct Response {
    Scalar onset = 0.0, removal = 0.0;  ///< [s]
    bool has_removal = false;
    Scalar max_onset = 0.0, max_removal = 0.0;  ///< [m]
  };

  const Scenario* s_;
  Scalar dt_;          ///< Controller period [s]
  std::size_t n_avg_;  ///< Steps in the trailing mean
  std::vector<PhaseAcc> phases_;
  std::vector<Window> windows_;
  std::vector<Response> responses_;  ///< Reserved up front (at most 5): on_row never allocates
  std::vector<Step> recent_;         ///< Ring of the last n_avg - 1 steps
  std::size_t recent_next_ = 0, recent_count_ = 0;
  std::size_t steps_ = 0;
  Scalar last_t_ = 0.0;
  Scalar max_abs_e_ = 0.0;
  bool out_of_memory_ = false;
};

/// The metrics of a log that holds every controller step (log.decimation 1, as `fly` records):
/// SummaryBuilder fed its rows.
Summary summarize(const Scenario& s, const record::FlightLog& log);

/// summary.json text (pretty, 2-space indent, keys in a fixed order, trailing newline). Values that
/// do not exist (no fault, no convergence) are null. with_timing = false leaves out the wall-clock
/// figures, the only part of a run's output that is not a pure function of the scenario.
std::string summary_json(const Summary& s, bool with_timing = true);

}  // namespace supertwist::experiment
