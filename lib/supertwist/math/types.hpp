// Project-wide scalar and fixed-size Eigen aliases.
//
// Everything in supertwist is double precision and fixed size: no VectorXd,
// no heap in a control or physics step.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace supertwist {

using Scalar = double;
template <int N>
using Vector = Eigen::Matrix<Scalar, N, 1>;
template <int R, int C>
using Matrix = Eigen::Matrix<Scalar, R, C>;

using Vec3 = Vector<3>;
using Vec4 = Vector<4>;
using Mat3 = Matrix<3, 3>;
using Quat = Eigen::Quaternion<Scalar>;

/// Standard gravity used by the paper [m/s^2] (g = 9.81, Section I).
inline constexpr Scalar kGravity = 9.81;
inline constexpr Scalar kPi = 3.14159265358979323846;

}  // namespace supertwist
