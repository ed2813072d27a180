#include "supertwist/control/thrust_normalizer.hpp"

#include <cmath>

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
  scale_ = p_.hover_thrust / (model.mass_kg * model.gravity);
}

Scalar ThrustNormalizer::normalize(Scalar f_N) const noexcept {
  if (!std::isfinite(f_N)) return p_.min_thrust;
  return math::clamp(f_N * scale_, p_.min_thrust, p_.max_thrust);
}

}  // namespace supertwist::control
