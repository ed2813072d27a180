// Aerodynamic model of the paper, (1b): lift L = C_L [0, 0, |v|^2] and drag
// D = C_D |v| v, both in the inertial frame and both *subtracted* in (1b).
// Their body-frame projections L_B = R^T L, D_B = R^T D enter the observer (7).
#pragma once

#include "supertwist/math/types.hpp"

namespace supertwist::math {

/// Lift and drag coefficients identified in the paper (Section IV).
struct AeroCoefficients {
  Scalar c_lift = 1.2;   ///< C_L [N s^2/m^2], lift along inertial z (subtracted in (1b)).
  Scalar c_drag = 0.04;  ///< C_D [N s^2/m^2], drag along the velocity (subtracted in (1b)).
};

/// L = C_L [0, 0, |v|^2] [N], inertial frame.
inline Vec3 lift_W(const Vec3& v_W, Scalar c_lift) noexcept {
  return {0.0, 0.0, c_lift * v_W.squaredNorm()};
}

/// D = C_D |v| v [N], inertial frame.
inline Vec3 drag_W(const Vec3& v_W, Scalar c_drag) noexcept { return c_drag * v_W.norm() * v_W; }

/// L + D [N] in the inertial frame: the total aerodynamic force subtracted in (1b).
inline Vec3 aero_force_W(const Vec3& v_W, const AeroCoefficients& c) noexcept {
  return lift_W(v_W, c.c_lift) + drag_W(v_W, c.c_drag);
}

/// R^T (L + D) [N]: the body-frame projection used in (4) and (7).
inline Vec3 aero_force_B(const Mat3& R_WB, const Vec3& v_W, const AeroCoefficients& c) noexcept {
  return R_WB.transpose() * aero_force_W(v_W, c);
}

}  // namespace supertwist::math
