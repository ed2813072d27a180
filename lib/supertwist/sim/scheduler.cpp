#include "supertwist/sim/scheduler.hpp"

#include "supertwist/math/params_check.hpp"

namespace supertwist::sim {

void Rates::validate() const {
  fields::check_fields(*this);
  auto divides = [this](const char* key, int rate) {
    if (rate > physics_hz || physics_hz % rate != 0) {
      throw fields::FieldError(fields::full_key(kSection, key),
                               std::to_string(rate) + " Hz does not divide the physics rate " +
                                   std::to_string(physics_hz) +
                                   " Hz (allowed: a divisor of rates.physics)");
    }
  };
  divides("controller", controller_hz);
  divides("inner_loop", inner_loop_hz);
  if (mocap_hz > physics_hz) {
    throw fields::FieldError(
        fields::full_key(kSection, "mocap"),
        "must not exceed rates.physics (" + std::to_string(physics_hz) + " Hz)");
  }
}

}  // namespace supertwist::sim
