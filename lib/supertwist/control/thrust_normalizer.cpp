#include "supertwist/control/thrust_normalizer.hpp"

#include <cmath>
#include <limits>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {

void ThrustNormalizerParams::validate() const {
  fields::check_fields(*this);
  if (!(min_thrust < max_thrust)) {
    throw fields::FieldError(kSection, "min (" + check::format_value(min_thrust) +
                                           ") must be < max (" + check::format_value(max_thrust) +
                                           ")");
  }
}

ThrustNormalizer::ThrustNormalizer(const VehicleModel& model, const ThrustNormalizerParams& p)
    : p_(p) {
  model.validate();
  p_.validate();
  weight_N_ = model.mass_kg * model.gravity;
  scale_ = p_.hover_thrust / weight_N_;
}

bool ThrustNormalizer::set_hover_thrust(Scalar hover_thrust) noexcept {
  if (!(hover_thrust > 0.0 && hover_thrust < 1.0)) return false;  // NaN fails too
  p_.hover_thrust = hover_thrust;
  scale_ = p_.hover_thrust / weight_N_;
  return true;
}

Scalar ThrustNormalizer::normalize(Scalar f_N) const noexcept {
  if (!std::isfinite(f_N)) return p_.min_thrust;
  return math::clamp(f_N * scale_, p_.min_thrust, p_.max_thrust);
}

Scalar effective_hover_thrust(Scalar hover_thrust, Scalar f_th_N, Scalar f_loss_N) noexcept {
  const Scalar made = f_th_N - f_loss_N;
  if (!std::isfinite(hover_thrust) || !std::isfinite(f_th_N) || !std::isfinite(made) ||
      made <= 0.0) {
    return std::numeric_limits<Scalar>::quiet_NaN();
  }
  return hover_thrust * f_th_N / made;
}

}  // namespace supertwist::control
