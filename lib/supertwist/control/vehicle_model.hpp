// The controller's model of the vehicle: what the observer (7) and the controller (12)-(13)
// assume about mass, gravity and aerodynamics. One struct, shared by both, so the two can
// never disagree; the simulator's plant has its own parameters (a mismatch is an experiment).
#pragma once

#include "supertwist/math/aerodynamics.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

struct VehicleModel {
  Scalar mass_kg = 0.80;        ///< M [kg], > 0 (assumed QAV250-class vehicle, docs/design.md).
  Scalar gravity = kGravity;    ///< g [m/s^2], > 0.
  math::AeroCoefficients aero;  ///< C_L = 1.2, C_D = 0.04 (paper, Section IV), >= 0.
  void validate() const;        ///< Throws std::invalid_argument naming the bad field.
};

}  // namespace supertwist::control
