// Hover calibration: the normalised thrust that really hovers the vehicle, found in flight from
// the thrust-loss observer before the mission (thrust.calibrate_hover: S seconds, 0 = off).
//
// The vehicle holds trajectory(0) (zero velocity and acceleration, its yaw) for S seconds with the
// observer running and the controller compensating as usual, and no scheduled fault. If the
// configured thrust.hover h_cfg is wrong (motors weaker or stronger than believed), the observer
// sees a constant loss. Each controller step k of the second half of the window (elapsed time
// >= S / 2: the climb to trajectory(0) and the observer's convergence are over by then) gives
//   h_k = effective_hover_thrust(h_cfg, f_th,k, c_k)      (thrust_normalizer.hpp)
// with f_th,k the thrust the controller computed and c_k the loss it compensates (the paper
// design's v1, the adaptive design's f̂: ObserverOutput::compensated_N). The estimate is the
// median of the h_k (robust to the noise of the estimate and to a few bad steps). It is accepted
// when it is within kMaxHoverDeviation (30 %) of h_cfg, inside (0, 1), and settled: the medians
// of the first and the second half of the h_k differ by at most kMaxHoverDrift (2 %) of h_cfg --
// a hover too short for the observer to converge (the estimate still moving) is refused, not
// flown on. Otherwise it is refused and the mission must not be flown with it.
//
// The caller then sets the normaliser to it and resets the observer (the loss it saw is now in
// the normaliser): OuterLoopController::recalibrate_hover(). The vehicle keeps holding
// trajectory(0), now on the calibrated normaliser, until its altitude has settled (HoverSettle:
// |z - z_d| <= 2 cm and |v_z| <= 5 cm/s for 0.5 s in a row, as measured), for at most another S
// seconds; the mission's t = 0 is the step after. A hover thrust that was wrong made the vehicle
// sag while the observer caught up (a 20 % weaker set of motors: 50 cm, still 12 cm low and
// climbing after 5 s); starting the mission from there would cost it that recovery.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "supertwist/math/types.hpp"

namespace supertwist::control {

/// The largest relative difference |h - h_cfg| / h_cfg a calibration may find and be accepted.
inline constexpr Scalar kMaxHoverDeviation = 0.30;
/// The largest difference between the medians of the window's two halves, relative to h_cfg.
inline constexpr Scalar kMaxHoverDrift = 0.02;

/// Why a calibration was not accepted.
enum class HoverRefusal : std::uint8_t {
  kNone,         ///< Accepted.
  kNoEstimate,   ///< No finite estimate in the second half of the hover.
  kOutOfRange,   ///< The estimate is outside (0, 1).
  kDeviation,    ///< More than kMaxHoverDeviation from the configured hover thrust.
  kNotSettled,   ///< The estimate still moved by more than kMaxHoverDrift over the window.
  kCrashed,      ///< The vehicle crashed during the hover (simulator).
  kInterrupted,  ///< The hover was cut short (a failsafe, the user: the PX4 bridge).
};

struct HoverCalibrationResult {
  Scalar seconds = 0.0;  ///< Length of the calibration hover [s].
  Scalar configured = std::numeric_limits<Scalar>::quiet_NaN();    ///< h_cfg (thrust.hover).
  Scalar hover_thrust = std::numeric_limits<Scalar>::quiet_NaN();  ///< Median; NaN: no sample.
  Scalar deviation = std::numeric_limits<Scalar>::quiet_NaN();     ///< (h - h_cfg) / h_cfg.
  /// (median of the window's second half - median of its first half) / h_cfg.
  Scalar drift = std::numeric_limits<Scalar>::quiet_NaN();
  std::size_t samples = 0;  ///< Controller steps the median was taken over.
  bool accepted = false;
  HoverRefusal refusal = HoverRefusal::kNone;
  const char* detail = "";  ///< A static text for kCrashed, kInterrupted (the crash's reason).
  /// After acceptance: how long the vehicle held trajectory(0) on the new normaliser before the
  /// mission started [s], and whether it settled (else the wait ran out at `seconds`).
  Scalar settle_seconds = 0.0;
  bool settled = false;
};

/// The altitude is settled: |z - z_d| <= kSettleAltitude and |v_z| <= kSettleClimb for
/// kSettleHold seconds in a row. Allocation-free.
inline constexpr Scalar kSettleAltitude = 0.02;  ///< [m]
inline constexpr Scalar kSettleClimb = 0.05;     ///< [m/s]
inline constexpr Scalar kSettleHold = 0.5;       ///< [s]
class HoverSettle {
 public:
  /// One controller step of dt [s]; true once settled (and from then on).
  bool update(Scalar e_z, Scalar v_z, Scalar dt) noexcept {
    const bool in = std::abs(e_z) <= kSettleAltitude && std::abs(v_z) <= kSettleClimb;
    held_s_ = in ? held_s_ + dt : 0.0;
    return held_s_ >= kSettleHold - 1e-9;
  }
  void reset() noexcept { held_s_ = 0.0; }

 private:
  Scalar held_s_ = 0.0;
};

/// Why it was refused, one line ("" when accepted): e.g. "estimated hover thrust 0.4100 is
/// +46.3 % from the configured 0.2803 (allowed within 30 %)".
std::string refusal_text(const HoverCalibrationResult& r);

class HoverCalibrator {
 public:
  /// `configured` = h_cfg in (0, 1), `seconds` > 0, `controller_hz` > 0: reserves room for every
  /// step of the second half of the window (add() never allocates).
  HoverCalibrator(Scalar configured, Scalar seconds, Scalar controller_hz);
  /// One controller step, `elapsed_s` after the calibration started: kept when elapsed_s >=
  /// seconds / 2 and the estimate is finite (and there is room). Allocation-free.
  void add(Scalar elapsed_s, Scalar f_th_N, Scalar compensated_loss_N) noexcept;
  /// The median and the decision (see the top of the file). Sorts the samples in place;
  /// allocation-free.
  [[nodiscard]] HoverCalibrationResult finish() noexcept;
  [[nodiscard]] Scalar seconds() const noexcept { return seconds_; }
  [[nodiscard]] Scalar configured() const noexcept { return configured_; }

 private:
  Scalar configured_;
  Scalar seconds_;
  std::vector<Scalar> samples_;  ///< In time order until finish() sorts them
  std::vector<Scalar> scratch_;  ///< For the halves' medians (reserved: no allocation)
};

}  // namespace supertwist::control
