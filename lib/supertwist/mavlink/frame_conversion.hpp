// Conversion between our frames and PX4's, written once (docs/design.md, "Frames and units").
//
// Ours: world ENU (x east, y north, z up; the paper's z-up inertial frame), body FLU (x forward,
// y left, z up along the thrust). PX4/MAVLink: world NED, body FRD. As in ROS/mavros:
//   (x, y, z)_NED = (y, x, -z)_ENU          positions, velocities, accelerations
//   (x, y, z)_FRD = (x, -y, -z)_FLU         body vectors (rates, forces)
//   q_NED_FRD = q_NED_ENU ⊗ q_ENU_FLU ⊗ q_FLU_FRD
// with q_NED_ENU a half turn about (1, 1, 0)/sqrt(2) and q_FLU_FRD a half turn about x. Both are
// their own inverses, so the same product (in the other order of frames) converts back.
// For ZYX Euler angles this means roll_NED = roll_ENU, pitch_NED = -pitch_ENU and
// yaw_NED = pi/2 - yaw_ENU. Each map is exact (signs and swaps only) up to rounding in q.
#pragma once

#include <array>

#include "supertwist/math/types.hpp"

namespace supertwist::mavlink {

/// World vector ENU -> NED [any unit].
[[nodiscard]] Vec3 ned_from_enu(const Vec3& v_ENU) noexcept;
/// World vector NED -> ENU.
[[nodiscard]] Vec3 enu_from_ned(const Vec3& v_NED) noexcept;
/// Body vector FLU -> FRD.
[[nodiscard]] Vec3 frd_from_flu(const Vec3& v_FLU) noexcept;
/// Body vector FRD -> FLU.
[[nodiscard]] Vec3 flu_from_frd(const Vec3& v_FRD) noexcept;

/// Heading [rad]: yaw_NED = pi/2 - yaw_ENU, wrapped to [-pi, pi).
[[nodiscard]] Scalar yaw_ned_from_enu(Scalar yaw_ENU) noexcept;
/// Heading [rad]: yaw_ENU = pi/2 - yaw_NED, wrapped to [-pi, pi).
[[nodiscard]] Scalar yaw_enu_from_ned(Scalar yaw_NED) noexcept;

/// Attitude: q_ENU_FLU (body FLU -> world ENU) to q_NED_FRD (body FRD -> world NED).
[[nodiscard]] Quat q_ned_frd_from_enu_flu(const Quat& q_ENU_FLU) noexcept;
/// Attitude: q_NED_FRD to q_ENU_FLU.
[[nodiscard]] Quat q_enu_flu_from_ned_frd(const Quat& q_NED_FRD) noexcept;

/// ZYX Euler angles [rad] of the same attitude: ours (paper's Phi) -> PX4's roll, pitch, yaw.
[[nodiscard]] Vec3 euler_ned_frd_from_enu_flu(const Vec3& euler_ENU_FLU) noexcept;
/// ZYX Euler angles [rad]: PX4's -> ours.
[[nodiscard]] Vec3 euler_enu_flu_from_ned_frd(const Vec3& euler_NED_FRD) noexcept;

/// MAVLink's quaternion order (w, x, y, z as floats) to Eigen, and back. No normalisation:
/// a non-unit or non-finite quaternion is passed on as it is, for the caller to judge.
[[nodiscard]] Quat quat_from_wxyz(const std::array<float, 4>& wxyz) noexcept;
[[nodiscard]] std::array<float, 4> wxyz_from_quat(const Quat& q) noexcept;

}  // namespace supertwist::mavlink
