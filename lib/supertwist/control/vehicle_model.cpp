#include "supertwist/control/vehicle_model.hpp"

#include "supertwist/math/params_check.hpp"

namespace supertwist::control {

void VehicleModel::validate() const {
  check::positive("model.mass", mass_kg);
  check::positive("model.gravity", gravity);
  check::non_negative("model.c_lift", aero.c_lift);
  check::non_negative("model.c_drag", aero.c_drag);
}

}  // namespace supertwist::control
