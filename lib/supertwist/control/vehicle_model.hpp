// The controller's model of the vehicle: what the observer (7) and the controller (12)-(13)
// assume about mass, gravity and aerodynamics. One struct, shared by both, so the two can
// never disagree; the simulator's plant has its own parameters (a mismatch is an experiment).
#pragma once

#include "supertwist/math/aerodynamics.hpp"
#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

struct VehicleModel {
  Scalar mass_kg = 0.80;        ///< M [kg], > 0 (assumed QAV250-class vehicle, docs/design.md).
  Scalar gravity = kGravity;    ///< g [m/s^2], > 0.
  math::AeroCoefficients aero;  ///< C_L = 1.2, C_D = 0.04 (paper, Section IV), >= 0.
  void validate() const;        ///< The table; throws fields::FieldError ("model.mass").

  static constexpr const char* kSection = "model";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"mass", "kg", Range::positive(1000.0)}, p.mass_kg);
    v(Field{"gravity", "m/s^2", Range::positive(100.0)}, p.gravity);
    v(Field{"c_lift", "N s^2/m^2", Range::non_negative(100.0)}, p.aero.c_lift);
    v(Field{"c_drag", "N s^2/m^2", Range::non_negative(100.0)}, p.aero.c_drag);
  }
};

}  // namespace supertwist::control
