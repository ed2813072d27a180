// Metrics of one flight, as written to summary.json (docs/design.md contract):
//   phases[]: t0, t1, rms_ez, rms_e, max_abs_ez over the samples with t0 <= t < t1;
//   observer: convergence_time seconds from each fault onset until the 0.25 s trailing moving
//                              average of f_loss - f̂_loss stays within ±5 % of the fault's size,
//                              "stays" meaning up to the next event: the start of the fault's
//                              removal (t_end - ramp; an abrupt removal is faster than any bounded
//                              observer can follow) or a switch of the compensation (a thrust step
//                              the motors lag behind). The fault's size is the median |f_loss| on the
//                              profile's plateau. The worst onset is reported; null if one never
//                              settled;
//             rms_error       RMS of f_loss - f̂_loss from onset + convergence_time to the end of
//                              the fault window [N] (null without convergence) -- an abrupt removal
//                              (size / ramp > beta, so Assumption 1 does not hold) is left out: the
//                              interval then ends where the removal begins; rms_error_ratio
//                              = rms_error / size; rms_error_whole_window over the whole window;
//   status: "completed" (the whole mission was flown), "crashed" (the simulated vehicle hit the
//           ground, tipped over or diverged: see crash), "not_flown" (a real vehicle never took
//           off under our control: see failure) or "aborted" (the mission was cut short: a
//           failsafe or an interrupt ended it early; see failure); complete = (status == completed);
//   and the flight's rows and timing (wall time, real-time factor).
#pragma once

#include <string>
#include <vector>

#include "supertwist/experiment/scenario.hpp"
#include "supertwist/sim/flight_log.hpp"

namespace supertwist::experiment {

struct PhaseMetrics {
  Scalar t0 = 0.0, t1 = 0.0;  ///< [s]
  Scalar rms_ez = 0.0;        ///< RMS of z - z_d [m] (meaningless, and null in JSON, when samples == 0)
  Scalar rms_e = 0.0;         ///< RMS of |x - x_d| [m]
  Scalar max_abs_ez = 0.0;    ///< max |z - z_d| [m]
  std::size_t samples = 0;    ///< Log rows in [t0, t1); 0: nothing was flown in the phase
};

struct FaultWindowMetrics {
  Scalar onset = 0.0, end = 0.0;   ///< Window [s]
  Scalar rms_end = 0.0;            ///< End of the accuracy interval [s] (see rms_error)
  Scalar size_N = 0.0;             ///< Median |f_loss| on the profile's plateau [N]
  Scalar convergence_time = -1.0;  ///< [s] after onset; < 0 when it never converged
  Scalar rms_error_N = -1.0;       ///< After convergence; < 0 when it never converged
};

struct ObserverMetrics {
  std::vector<FaultWindowMetrics> windows;  ///< One per fault onset (uniform + per motor).
  /// Worst convergence time over the windows [s]; < 0 if there is no fault or one never converged.
  Scalar convergence_time = -1.0;
  Scalar rms_error_N = -1.0;     ///< RMS of f_loss - f̂_loss over all windows after convergence.
  Scalar rms_error_ratio = -1.0; ///< rms_error / the largest window size.
  Scalar rms_error_window_N = -1.0;  ///< RMS over the whole fault windows (converged or not).
  bool converged = false;        ///< Every window converged.
};

/// How a flight ended (summary.json "status").
enum class FlightStatus { kCompleted, kCrashed, kNotFlown, kAborted };
/// "completed", "crashed", "not_flown", "aborted".
const char* to_string(FlightStatus s) noexcept;

struct Summary {
  std::string scenario;
  Scalar duration = 0.0;
  std::size_t rows = 0;
  FlightStatus status = FlightStatus::kCompleted;
  std::string failure;  ///< Why the mission did not fly or was cut short (kNotFlown, kAborted).
  bool crashed = false;  ///< status == kCrashed
  Scalar crash_time = 0.0;
  std::string crash_reason;
  std::vector<PhaseMetrics> phases;
  ObserverMetrics observer;
  Scalar wall_time_s = 0.0;
  Scalar real_time_factor = 0.0;
};

/// Computes the metrics from a flight's log (pure function of scenario and log).
Summary summarize(const Scenario& s, const sim::FlightLog& log);

/// summary.json text (pretty, 2-space indent, keys in a fixed order, trailing newline). Values that
/// do not exist (no fault, no convergence) are null. with_timing = false leaves out the wall-clock
/// figures, the only part of a run's output that is not a pure function of the scenario.
std::string summary_json(const Summary& s, bool with_timing = true);

}  // namespace supertwist::experiment
