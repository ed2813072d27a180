// Thrust normalisation: the autopilot takes a collective thrust in [0, 1], the controller
// computes newtons. As in the paper (Section IV, after [18, Sec. IV.A]) the scaling factor is
// found by hovering: the normalised thrust that holds the vehicle is `hover_thrust`, so
//   T_norm = f_th * hover_thrust / (M g),   clamped to [min_thrust, max_thrust].
#pragma once

#include "supertwist/control/vehicle_model.hpp"
#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

struct ThrustNormalizerParams {
  /// Normalised thrust that hovers the vehicle, in (0, 1). The default is the assumed
  /// QAV250-class vehicle of docs/design.md: 0.80 kg * 9.81 / (4 * 7.0 N) = 0.2803.
  Scalar hover_thrust = 0.80 * kGravity / 28.0;
  Scalar min_thrust = 0.02;  ///< Lower limit [0..1]: keeps the motors spinning (idle).
  Scalar max_thrust = 0.95;  ///< Upper limit [0..1]: leaves headroom for attitude control.
  /// Hover calibration before the mission [s]; 0: off. Not used by the normaliser itself: the
  /// simulator's closed loop and the PX4 bridge hover this long at trajectory(0) and set
  /// hover_thrust from the observer (hover_calibration.hpp) before the mission starts.
  Scalar calibrate_hover_s = 0.0;
  /// The table, plus min < max. Throws fields::FieldError ("thrust.hover").
  void validate() const;

  static constexpr const char* kSection = "thrust";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"hover", "", Range::open(0.0, 1.0)}, p.hover_thrust);
    v(Field{"min", "", Range::closed(0.0, 1.0)}, p.min_thrust);
    v(Field{"max", "", Range::closed(0.0, 1.0)}, p.max_thrust);
    v(Field{"calibrate_hover", "s", Range::closed(0.0, 120.0)}, p.calibrate_hover_s);
  }
};

/// The hover thrust a thrust-loss estimate implies. The normaliser turns T_norm into
/// f_th = T_norm (M g) / hover_thrust newtons; if the motors make f_th - f_loss instead, and the
/// thrust is proportional to T_norm (an effectiveness loss, the model of PX4's hover thrust
/// estimator), the normalised thrust that really hovers the vehicle is
///   hover_thrust * f_th / (f_th - f_loss).
/// Near hover f_th is about M g, so an additive loss gives the same to first order. NaN when
/// f_th - f_loss <= 0 or an input is not finite. The mass cancels: only the ratio matters.
[[nodiscard]] Scalar effective_hover_thrust(Scalar hover_thrust, Scalar f_th_N,
                                            Scalar f_loss_N) noexcept;

class ThrustNormalizer {
 public:
  explicit ThrustNormalizer(const VehicleModel& model = {}, const ThrustNormalizerParams& p = {});
  /// Newtons -> normalised thrust, clamped. A non-finite input gives min_thrust.
  [[nodiscard]] Scalar normalize(Scalar f_N) const noexcept;
  /// Normalised thrust -> newtons (no clamp).
  [[nodiscard]] Scalar to_newtons(Scalar thrust_norm) const noexcept {
    return thrust_norm / scale_;
  }
  /// Thrust limits in newtons corresponding to [min_thrust, max_thrust].
  [[nodiscard]] Scalar min_newtons() const noexcept { return to_newtons(p_.min_thrust); }
  [[nodiscard]] Scalar max_newtons() const noexcept { return to_newtons(p_.max_thrust); }
  [[nodiscard]] Scalar scale() const noexcept { return scale_; }  ///< [1/N]
  [[nodiscard]] const ThrustNormalizerParams& params() const noexcept { return p_; }
  /// A new hover thrust (a hover calibration's result), in (0, 1); the limits stay. Returns false
  /// and changes nothing when it is outside (0, 1) or not finite. Allocation-free.
  bool set_hover_thrust(Scalar hover_thrust) noexcept;

 private:
  ThrustNormalizerParams p_;
  Scalar weight_N_;  ///< M g of the model [N]
  Scalar scale_;
};

}  // namespace supertwist::control
