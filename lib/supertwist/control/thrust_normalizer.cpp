#include "supertwist/control/thrust_normalizer.hpp"

#include <cmath>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {

void ThrustNormalizerParams::validate() const {
  check::in_range("normalizer.hover_thrust", hover_thrust, 1e-3, 0.999);
  check::in_range("normalizer.min_thrust", min_thrust, 0.0, 1.0);
  check::in_range("normalizer.max_thrust", max_thrust, 0.0, 1.0);
  if (!(min_thrust < max_thrust)) {
    check::fail("normalizer.min_thrust", min_thrust, "must be < normalizer.max_thrust");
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
