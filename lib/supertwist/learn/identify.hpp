// Identifying the hover thrust and the lift and drag coefficients of the paper's (1b) from a
// recorded flight (`supertwist identify`).
//
// The regression. (1b), M v̇ = -M g e3 + R e3 T - D - L with D = C_D |v| v and L = C_L [0, 0, |v|^2]
// (world ENU, z up), with the thrust T = u M g / h of the normalised thrust u and the hover thrust
// h, divided by M, is linear in θ = [g/h, C_D/M, C_L/M]:
//   v̇ + g e3 = (g/h) u R e3 - (C_D/M) |v| v - (C_L/M) [0, 0, |v|^2].
// Differentiating a measured velocity amplifies its noise, so the fit uses the integrated form over
// short windows [t_a, t_b] (`window_s` long, by default the longer of 0.25 s and 5 sample
// intervals; consecutive, sharing no sample):
//   v(t_b) - v(t_a) + g e3 (t_b - t_a) = θ1 ∫ u R e3 dt - θ2 ∫ |v| v dt - θ3 ∫ [0, 0, |v|^2] dt,
// each integral the trapezoid over the velocity samples inside the window; every window gives three
// rows (x, y, z) of A θ = y, solved by least squares. Then h = g/θ1, C_D = M θ2, C_L = M θ3: the
// flight determines C/M, so C_L and C_D are in the units of the mass given (the model's, 0.8 kg by
// default); h does not depend on M. The thrust is taken as proportional to u (the simulator's mixer
// makes it so; on PX4, THR_MDL_FAC).
//
// Signals on the velocity samples' times (sample_s): the thrust direction R e3 from the attitude
// samples either side, interpolated and renormalised; u is the commanded normalised thrust, held
// from its publication (arrival_s) until the next, passed through the motors' first-order lag
//   τ u̇_f = u - u_f   (`motor_lag_s` = τ, the observer's 0.025 s by default; 0: no filter),
// integrated exactly for the held command and started at the first command.
//
// Which samples: every sample of an airborne interval that starts with the vehicle flying (a
// log.csv); after a takeoff, from `settle_s` after the vehicle first rose `min_height` above the
// takeoff point, at least `min_height` above it, until `before_landing_s` before touchdown (clear
// of the ground, as the replay's near-hover window); none while this project injected a fault
// (a log.csv's fault_active) or within 5 τ after it, where the logged thrust is not the motors'. A
// window is dropped if a sample in it is not finite or two samples are further apart than 2.5
// median sample intervals and a quarter of the window (at most half the window).
//
// Confidence intervals (95 %): σ² (AᵀA)⁻¹ with σ² = RSS / (rows - fitted), the parameter's ± 1.96 σ
// mapped through h = g/θ1 (first order) and C = M θ, then inflated for the correlation left between
// consecutive windows: with ρ the lag-1 autocorrelation of the residuals (each axis, consecutive
// windows), the effective number of rows is n (1 - ρ)/(1 + ρ) and the intervals grow by
// sqrt((1 + ρ)/(1 - ρ)) when ρ > 0. The residuals are the model error as much as the noise, so the
// intervals measure how well (1b) explains the flight, not a guaranteed bound.
//
// Identifiability. Lift and drag need a manoeuvre: the fit refuses (DataError) when the windows
// hold less than `min_manoeuvre_s` at a horizontal speed of `min_speed` or more ("no horizontal
// manoeuvre"), when the regressors, each column scaled to unit norm, have a condition number above
// `max_condition` (nearly collinear), or when the 95 % interval of C_L or C_D includes zero (the
// flight does not tell the coefficient from none: too slow, too short or too noisy). Fitting
// the hover thrust alone (`fit = kHoverOnly`, `--only hover`) keeps lift and drag at `known_aero`
// (the scenario's model, zero for a foreign log) and needs no manoeuvre.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>

#include "supertwist/learn/flight_data.hpp"
#include "supertwist/math/aerodynamics.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::learn {

enum class IdentifyFit {
  kAll,        ///< h, C_L and C_D
  kHoverOnly,  ///< h alone, lift and drag taken as known_aero
};

struct IdentifyOptions {
  IdentifyFit fit = IdentifyFit::kAll;
  Scalar mass_kg = 0.80;       ///< M [kg] the coefficients are given for (the model's)
  Scalar gravity = kGravity;   ///< g [m/s^2]
  Scalar motor_lag_s = 0.025;  ///< τ of the motors' first-order lag [s]; 0: u unfiltered
  /// Integration window [s]; 0: automatic, the longer of 0.25 s and 5 median sample intervals.
  Scalar window_s = 0.0;
  math::AeroCoefficients known_aero{0.0, 0.0};  ///< C_L, C_D of a hover-only fit
  Scalar min_height = 0.5;                      ///< after a takeoff: above the takeoff point [m]
  Scalar settle_s = 1.0;          ///< after a takeoff: after first reaching min_height [s]
  Scalar before_landing_s = 1.0;  ///< before touchdown [s]
  Scalar min_speed = 0.3;         ///< horizontal speed of a manoeuvre [m/s]
  Scalar min_manoeuvre_s = 1.0;   ///< time at min_speed or faster lift and drag need [s]
  Scalar max_condition = 1e4;     ///< of the column-scaled regressors
  std::size_t min_windows = 5;    ///< fewer windows: refused
  void validate() const;          ///< Throws std::invalid_argument naming the option.
};

/// One identified value and the half-width of its 95 % confidence interval (NaN: not fitted).
struct Estimate {
  Scalar value = std::numeric_limits<Scalar>::quiet_NaN();
  Scalar ci95 = std::numeric_limits<Scalar>::quiet_NaN();
};

struct IdentifyResult {
  IdentifyOptions options;
  std::string source;                 ///< the log
  std::string format;                 ///< "ulog" or "log.csv"
  bool aero_fitted = false;           ///< C_L and C_D fitted (else known_aero)
  Estimate hover;                     ///< h, normalised
  Estimate c_lift;                    ///< C_L [N s^2/m^2] for mass_kg
  Estimate c_drag;                    ///< C_D [N s^2/m^2] for mass_kg
  Scalar window_s = 0.0;              ///< the window used [s]
  Scalar sample_interval_s = 0.0;     ///< median interval of the velocity samples used [s]
  std::size_t windows = 0;            ///< used
  std::size_t fault_samples = 0;      ///< left out: during an injected fault (and 5 τ after)
  std::size_t dropped_windows = 0;    ///< with a gap or a non-finite sample
  Scalar seconds = 0.0;               ///< flight time in the windows [s]
  Scalar residual_rms = 0.0;          ///< of the rows, as a velocity change [m/s]
  Scalar residual_rms_accel = 0.0;    ///< the same per second of window [m/s^2]
  Scalar condition = 0.0;             ///< of the column-scaled regressors (1 for a hover-only fit)
  Scalar autocorrelation = 0.0;       ///< ρ of consecutive windows' residuals
  Scalar ci_inflation = 1.0;          ///< sqrt((1 + ρ)/(1 - ρ)), at least 1
  Scalar max_horizontal_speed = 0.0;  ///< over the windows [m/s]
  Scalar manoeuvre_s = 0.0;  ///< time in the windows at min_speed or faster horizontally [s]
  Scalar max_speed = 0.0;    ///< over the windows [m/s]
  /// The hover thrust the log's thrust was normalised with (thrust.hover, MPC_THR_HOVER).
  std::optional<Scalar> configured_hover;
  std::string configured_hover_from;
};

/// Fits (1b) to the flight. Throws DataError (one line) when there is no usable window, too few,
/// a non-positive thrust gain, or (fit = kAll) lift and drag are not identifiable.
IdentifyResult identify(const FlightData& data, const IdentifyOptions& options);

/// The scenario fragment of `identify`: thrust: {hover}, model: {mass, c_lift, c_drag} (the
/// controller's model; a hover-only fit writes thrust alone), the confidence intervals, residual,
/// windows and source in comments, and the simulator's vehicle with the same dynamics as a
/// commented vehicle: section (mass, motor_max_thrust = M g / (4 h), c_lift, c_drag,
/// motor_time_constant = the lag used).
std::string identification_fragment(const IdentifyResult& r);
/// A short human summary (values ± 95 % intervals, windows, residual, condition).
std::string identification_summary(const IdentifyResult& r);

}  // namespace supertwist::learn
