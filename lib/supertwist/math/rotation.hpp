// Attitude kinematics of the paper, eq. (2a) and (2b).
//
// Euler angles are Phi = [phi, theta, psi] (roll, pitch, yaw) in the ZYX
// convention: R(Phi) = Rz(psi) Ry(theta) Rx(phi) maps body vectors to the
// inertial (z-up) frame. The paper's (1c) writes R_a^{-1}; it means the R_q of
// (2b), the matrix with omega_B = R_q(Phi) dPhi/dt.
#pragma once

#include "supertwist/math/types.hpp"

namespace supertwist::math {

/// Sines and cosines of Phi = [phi, theta, psi], computed once and shared by R(Phi) and
/// R_q(Phi) inside a control step (trigonometry is most of a step's cost).
struct EulerTrig {
  Scalar cos_phi, sin_phi;      ///< of the roll phi
  Scalar cos_theta, sin_theta;  ///< of the pitch theta
  Scalar cos_psi, sin_psi;      ///< of the yaw psi
  explicit EulerTrig(const Vec3& euler) noexcept;
};

/// R(Phi) of (2a) from precomputed sines and cosines.
Mat3 rotation_from_euler(const EulerTrig& t) noexcept;

/// R_q(Phi) of (2b) from precomputed sines and cosines.
Mat3 euler_rate_matrix(const EulerTrig& t) noexcept;

/// R(Phi) of (2a): body-to-inertial rotation from Euler angles [rad].
Mat3 rotation_from_euler(const Vec3& euler) noexcept;

/// R_q(Phi) of (2b): maps Euler-angle rates to body rates, omega_B = R_q dPhi/dt.
Mat3 euler_rate_matrix(const Vec3& euler) noexcept;

/// ZYX Euler angles [rad] of a rotation matrix; phi, psi in [-pi, pi], theta in [-pi/2, pi/2].
Vec3 euler_from_rotation(const Mat3& R_WB) noexcept;

/// Unit quaternion of R(Phi).
Quat quaternion_from_euler(const Vec3& euler) noexcept;

/// ZYX Euler angles [rad] of a unit quaternion (same ranges as euler_from_rotation).
Vec3 euler_from_quaternion(const Quat& q_WB) noexcept;

/// Skew-symmetric matrix [v]x with [v]x w = v x w.
Mat3 skew(const Vec3& v) noexcept;

}  // namespace supertwist::math
