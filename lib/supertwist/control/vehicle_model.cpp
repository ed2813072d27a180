#include "supertwist/control/vehicle_model.hpp"

#include "supertwist/math/params_check.hpp"

namespace supertwist::control {

void VehicleModel::validate() const { fields::check_fields(*this); }

}  // namespace supertwist::control
