#include "supertwist/mavlink/frame_conversion.hpp"

#include <cmath>

#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::mavlink {
namespace {
// Half turn about (1, 1, 0)/sqrt(2): the matrix [[0,1,0],[1,0,0],[0,0,-1]] mapping ENU to NED.
const Quat kQ_NED_ENU(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
// Half turn about x: diag(1, -1, -1), mapping FRD to FLU.
const Quat kQ_FLU_FRD(0.0, 1.0, 0.0, 0.0);
}  // namespace

Vec3 ned_from_enu(const Vec3& v) noexcept { return {v.y(), v.x(), -v.z()}; }
Vec3 enu_from_ned(const Vec3& v) noexcept { return {v.y(), v.x(), -v.z()}; }
Vec3 frd_from_flu(const Vec3& v) noexcept { return {v.x(), -v.y(), -v.z()}; }
Vec3 flu_from_frd(const Vec3& v) noexcept { return {v.x(), -v.y(), -v.z()}; }

Scalar yaw_ned_from_enu(Scalar yaw_ENU) noexcept { return math::wrap_pi(0.5 * kPi - yaw_ENU); }
Scalar yaw_enu_from_ned(Scalar yaw_NED) noexcept { return math::wrap_pi(0.5 * kPi - yaw_NED); }

Quat q_ned_frd_from_enu_flu(const Quat& q_ENU_FLU) noexcept {
  return kQ_NED_ENU * q_ENU_FLU * kQ_FLU_FRD;
}
// q_ENU_NED = q_NED_ENU^-1 and q_FRD_FLU = q_FLU_FRD^-1; for half turns the inverse is -q,
// and the two signs cancel.
Quat q_enu_flu_from_ned_frd(const Quat& q_NED_FRD) noexcept {
  return kQ_NED_ENU * q_NED_FRD * kQ_FLU_FRD;
}

Vec3 euler_ned_frd_from_enu_flu(const Vec3& euler_ENU_FLU) noexcept {
  return math::euler_from_quaternion(
      q_ned_frd_from_enu_flu(math::quaternion_from_euler(euler_ENU_FLU)));
}
Vec3 euler_enu_flu_from_ned_frd(const Vec3& euler_NED_FRD) noexcept {
  return math::euler_from_quaternion(
      q_enu_flu_from_ned_frd(math::quaternion_from_euler(euler_NED_FRD)));
}

Quat quat_from_wxyz(const std::array<float, 4>& wxyz) noexcept {
  return Quat(static_cast<Scalar>(wxyz[0]), static_cast<Scalar>(wxyz[1]),
              static_cast<Scalar>(wxyz[2]), static_cast<Scalar>(wxyz[3]));
}
std::array<float, 4> wxyz_from_quat(const Quat& q) noexcept {
  return {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
          static_cast<float>(q.z())};
}

}  // namespace supertwist::mavlink
