// Replaying the thrust-loss observer on a recorded flight (`supertwist replay`), and the hover
// thrust it implies (`supertwist calibrate`).
//
// Resampling: the observer runs at `rate_hz` (the controller's rate) on a grid t_k = start + k/rate
// over each airborne interval, reset at each takeoff. At t_k it sees, of every signal, the last
// sample that has *arrived* by t_k (zero-order hold, never a later one), with the sample's age
// t_k - sample_s and `fresh` set when the state sample is new since t_{k-1}. The thrust of the step
// is the normalised thrust in force at t_k, in newtons through the normaliser:
//   f_th = T_norm * M g / h,   h = the configured hover thrust (MPC_THR_HOVER, thrust.hover or
//   --hover).
// The observer then estimates the thrust the motors do not make, f̂, and
//   ĥ_k = h * f_th / (f_th - f̂_k)   (control::effective_hover_thrust, with the compensated loss)
// is the normalised thrust that hovers the vehicle.
//
// Why the mass is not needed: every force the observer's (7) compares is M times an
// acceleration -- f_th by construction, gravity, and the drag and lift of a model given per
// kilogram -- so f̂ is M times the unexplained acceleration and ĥ, a ratio of forces, does not
// depend on M. M only scales the observer's gains; by default they act as on the paper's 0.8 kg
// vehicle. A foreign log's drag and lift are unknown and taken as zero unless a model is given;
// near hover they vanish anyway.
//
// The near-hover window: the steps of unaccelerated, slow, nearly level flight clear of the
// ground, where the thrust balances the weight and the drag is small -- a hover, a steady climb or
// descent. A step is in it when the vehicle has risen `min_height` above its takeoff point at least
// `settle_s` earlier (a land detector reports a takeoff while the motors still spool up on the
// ground, where the ground carries part of the weight), is at least `min_height` above that point
// and `before_landing_s` before touchdown, |v| <= max_speed, |a| <= max_accel (from the velocity
// samples `accel_window_s` apart, both already arrived), the tilt is at most max_tilt and no fault
// this project injected is active (a log.csv's fault_active: that loss is not the vehicle's). The
// hover thrust is the median of ĥ over the window; PX4's is the median of its estimate in force
// at the same steps.
#pragma once

#include <string>
#include <vector>

#include "supertwist/control/thrust_loss_observer.hpp"
#include "supertwist/control/vehicle_model.hpp"
#include "supertwist/learn/flight_data.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::learn {

/// The default model with neither drag nor lift.
[[nodiscard]] inline control::VehicleModel unknown_vehicle() noexcept {
  control::VehicleModel m;
  m.aero = {0.0, 0.0};
  return m;
}

struct ReplayOptions {
  /// M, g, C_L, C_D the observer assumes. By default the model's mass and gravity without drag
  /// or lift: a foreign vehicle's aerodynamics are unknown (the paper's lift, C_L |v|^2 along z,
  /// would be wrong in a climb). Give the scenario's model for a log of ours.
  control::VehicleModel model = unknown_vehicle();
  control::ObserverParams observer;
  Scalar rate_hz = 200.0;
  /// The hover thrust f_th is computed with; NaN: the log's configured_hover (else DataError).
  Scalar hover_thrust = std::numeric_limits<Scalar>::quiet_NaN();
  Scalar min_height = 0.5;        ///< above the takeoff point [m]
  Scalar settle_s = 1.0;          ///< after first reaching min_height [s]
  Scalar before_landing_s = 1.0;  ///< before touchdown [s]
  Scalar max_speed = 1.0;         ///< |v| at most [m/s]
  Scalar max_accel = 0.5;         ///< |a| at most [m/s^2]
  Scalar accel_window_s = 0.5;    ///< a from velocity samples this far apart [s]
  Scalar max_tilt = kPi / 18.0;   ///< tilt at most [rad] (10 deg)
  /// The longest airborne time replayed [s] (4 h: about 600 MB of steps at 200 Hz); a longer one
  /// is refused (a log's timestamps gone wrong would otherwise mean billions of steps).
  Scalar max_airborne_s = 4.0 * 3600.0;
  void validate() const;  ///< Throws std::invalid_argument naming the option.
};

/// One controller step of the replay.
struct ReplayRow {
  Scalar t = 0.0;  ///< [s] from the start of the log
  int flight = 0;  ///< which airborne interval (0, 1, ...)
  bool fresh = false;
  Scalar age_s = 0.0;  ///< age of the state sample [s]
  Vec3 v_W = Vec3::Zero();
  Vec3 euler = Vec3::Zero();
  Vec3 omega_B = Vec3::Zero();
  Scalar thrust = 0.0;  ///< normalised
  Scalar f_th_N = 0.0;
  control::ObserverOutput observer;
  Scalar hover_thrust = 0.0;  ///< ĥ (NaN when f_th - f̂ <= 0)
  Scalar px4_hover = 0.0;     ///< PX4's estimate in force (NaN: none yet / not logged)
  Scalar accel = 0.0;         ///< |a| from the velocity samples [m/s^2] (NaN: too early)
  Scalar height = 0.0;        ///< above the takeoff point [m]
  bool near_hover = false;
};

struct Spread {
  Scalar median = std::numeric_limits<Scalar>::quiet_NaN();
  Scalar q05 = std::numeric_limits<Scalar>::quiet_NaN();  ///< 5th percentile
  Scalar q95 = std::numeric_limits<Scalar>::quiet_NaN();  ///< 95th percentile
  std::size_t n = 0;
};

struct ReplayResult {
  ReplayOptions options;
  FlightData data;  ///< what was replayed (samples, sources, airborne intervals)
  Scalar hover_thrust_used = 0.0;
  std::vector<ReplayRow> rows;
  std::vector<Interval> window;  ///< the near-hover steps as merged intervals
  Scalar window_s = 0.0;         ///< their total length [s]
  Spread estimate;               ///< ĥ over the window
  Spread px4;                    ///< PX4's estimate over the window (n = 0: not logged)
};

/// Runs the observer over every airborne interval. Throws DataError when there is nothing to
/// replay (no hover thrust to start from, no step with every signal arrived, an empty
/// near-hover window).
ReplayResult replay(const FlightData& data, const ReplayOptions& options);

/// The replay's log.csv: one line per step (columns in replay_columns()).
std::string replay_log_csv(const ReplayResult& r);
/// Its column names, in order.
const std::vector<std::string>& replay_columns();
/// summary.json (hover_thrust {estimate, px4}, the window, the flights, the sources, options).
std::string replay_summary_json(const ReplayResult& r);
/// The scenario fragment of `calibrate`: thrust: {hover: ...} with its uncertainty in a comment.
std::string calibration_fragment(const ReplayResult& r);

}  // namespace supertwist::learn
