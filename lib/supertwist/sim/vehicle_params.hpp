// Plant parameters of the simulated quadrotor: the *true* vehicle, separate from the controller's
// control::VehicleModel so that a model mismatch can be studied.
//
// Every default is ASSUMED (the paper does not give its vehicle): a QAV250-class X-frame quadrotor
// with a Pixhawk (docs/design.md, "Default vehicle"), except C_L and C_D, which are the paper's
// identified values (Section IV).
#pragma once

#include <cmath>

#include "supertwist/math/aerodynamics.hpp"
#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::sim {

/// How the plant's lift grows with the air-relative velocity v_a (quadrotor_model.hpp).
enum class LiftLaw {
  kPaper,       ///< C_L |v_a|^2: (1b) as written, the default (vertical motion lifts too).
  kHorizontal,  ///< C_L (v_a,x^2 + v_a,y^2): lift from horizontal flight only (Remark 5).
};
/// "paper", "horizontal".
const char* lift_law_name(LiftLaw law) noexcept;

struct VehicleParams {
  Scalar mass_kg = 0.80;  ///< M [kg], > 0. ASSUMED.
  /// J [kg m^2] in the body frame (FLU), symmetric positive definite. ASSUMED
  /// diag(2.8e-3, 2.8e-3, 5.0e-3).
  Mat3 inertia_kgm2 = Vec3(2.8e-3, 2.8e-3, 5.0e-3).asDiagonal();
  Scalar arm_length_m = 0.125;           ///< Centre-to-motor distance [m], > 0. ASSUMED.
  Scalar max_thrust_per_motor_N = 7.0;   ///< Thrust at full throttle [N], > 0. ASSUMED.
  Scalar motor_time_constant_s = 0.025;  ///< First-order thrust lag tau [s], > 0. ASSUMED.
  /// Yaw reaction torque per unit thrust [m] (torque = c F, sign by rotor direction), >= 0.
  /// ASSUMED.
  Scalar yaw_moment_coefficient_m = 0.016;
  /// PX4 THR_MDL_FAC f: rel_thrust = f u^2 + (1 - f) u for throttle u in [0, 1]; f in [0, 1].
  /// ASSUMED 0.3.
  Scalar thrust_model_factor = 0.3;
  Scalar gravity = kGravity;    ///< g [m/s^2], >= 0 (0 allowed for analytic tests).
  math::AeroCoefficients aero;  ///< C_L = 1.2, C_D = 0.04 [N s^2/m^2] (paper, Section IV), >= 0.
  /// The plant's lift law (scenario key vehicle.lift, read beside the table below). The
  /// controller's and the observer's model keep the paper's (1b) whatever it is.
  LiftLaw lift = LiftLaw::kPaper;

  /// Total thrust at full throttle of all four motors [N].
  [[nodiscard]] Scalar max_total_thrust_N() const noexcept { return 4.0 * max_thrust_per_motor_N; }
  /// Normalised collective thrust that hovers this plant: M g / (4 F_max) (0.2803 by default).
  [[nodiscard]] Scalar hover_thrust() const noexcept {
    return mass_kg * gravity / max_total_thrust_N();
  }

  /// The table, plus: the inertia is symmetric positive definite, and the four motors lift the
  /// weight (M g < 4 F_max). (SimulatorParams adds: the motor lag spans a physics step.) Throws
  /// fields::FieldError naming the key ("vehicle.mass").
  void validate() const;

  static constexpr const char* kSection = "vehicle";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    // The lower ends: a gram, and a thousandth of a 30 g micro quadrotor's inertia; below them
    // the plant's accelerations overflow (1e-300 kg flew into a non-finite state).
    v(Field{"mass", "kg", Range::closed(1e-3, 1000.0)}, p.mass_kg);
    v(Field{"inertia", "kg m^2", Range::closed(1e-8, 1000.0)}, p.inertia_kgm2);  // its diagonal
    v(Field{"arm_length", "m", Range::positive(10.0)}, p.arm_length_m);
    v(Field{"motor_max_thrust", "N", Range::positive(10000.0)}, p.max_thrust_per_motor_N);
    v(Field{"motor_time_constant", "s", Range::positive(10.0)}, p.motor_time_constant_s);
    v(Field{"yaw_moment_coefficient", "m", Range::non_negative(1.0)}, p.yaw_moment_coefficient_m);
    v(Field{"thrust_model_factor", "", Range::closed(0.0, 1.0)}, p.thrust_model_factor);
    v(Field{"gravity", "m/s^2", Range::non_negative(100.0)}, p.gravity);
    v(Field{"c_lift", "N s^2/m^2", Range::non_negative(100.0)}, p.aero.c_lift);
    v(Field{"c_drag", "N s^2/m^2", Range::non_negative(100.0)}, p.aero.c_drag);
  }
};

/// The PX4 thrust curve (THR_MDL_FAC): relative thrust in [0, 1] of throttle u in [0, 1].
inline Scalar thrust_curve(Scalar u, Scalar f) noexcept { return (f * u + (1.0 - f)) * u; }

/// Inverse of thrust_curve: throttle u >= 0 for relative thrust t >= 0. Written as
/// u = 2 t / ((1 - f) + sqrt((1 - f)^2 + 4 f t)), which is exact for f = 0 and has no cancellation.
inline Scalar inverse_thrust_curve(Scalar t, Scalar f) noexcept {
  if (!(t > 0.0)) return 0.0;  // also keeps f = 1, t = 0 away from 0/0
  const Scalar a = 1.0 - f;
  return 2.0 * t / (a + std::sqrt(a * a + 4.0 * f * t));
}

}  // namespace supertwist::sim
