#include "supertwist/math/rotation.hpp"

#include <cmath>

namespace supertwist::math {

EulerTrig::EulerTrig(const Vec3& euler) noexcept
    : cos_phi(std::cos(euler.x())),
      sin_phi(std::sin(euler.x())),
      cos_theta(std::cos(euler.y())),
      sin_theta(std::sin(euler.y())),
      cos_psi(std::cos(euler.z())),
      sin_psi(std::sin(euler.z())) {}

Mat3 rotation_from_euler(const Vec3& euler) noexcept {
  return rotation_from_euler(EulerTrig(euler));
}

Mat3 euler_rate_matrix(const Vec3& euler) noexcept { return euler_rate_matrix(EulerTrig(euler)); }

Mat3 rotation_from_euler(const EulerTrig& t) noexcept {
  // Short local names so that the matrix reads like (2a): c = cos, s = sin; f = phi, t = theta,
  // p = psi.
  const Scalar cf = t.cos_phi, sf = t.sin_phi, ct = t.cos_theta, st = t.sin_theta;
  const Scalar cp = t.cos_psi, sp = t.sin_psi;
  Mat3 R;
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  return R;
}

Mat3 euler_rate_matrix(const EulerTrig& t) noexcept {
  const Scalar cf = t.cos_phi, sf = t.sin_phi, ct = t.cos_theta, st = t.sin_theta;  // as in (2a)
  Mat3 Rq;
  Rq << 1.0, 0.0, -st,   //
      0.0, cf, ct * sf,  //
      0.0, -sf, ct * cf;
  return Rq;
}

Vec3 euler_from_rotation(const Mat3& R) noexcept {
  // R(2,0) = -sin(theta); clamp against rounding just outside [-1, 1].
  const Scalar s = R(2, 0) > 1.0 ? 1.0 : (R(2, 0) < -1.0 ? -1.0 : R(2, 0));
  return {std::atan2(R(2, 1), R(2, 2)), -std::asin(s), std::atan2(R(1, 0), R(0, 0))};
}

Quat quaternion_from_euler(const Vec3& euler) noexcept {
  const Scalar hf = 0.5 * euler.x(), ht = 0.5 * euler.y(), hp = 0.5 * euler.z();
  const Scalar cf = std::cos(hf), sf = std::sin(hf);
  const Scalar ct = std::cos(ht), st = std::sin(ht);
  const Scalar cp = std::cos(hp), sp = std::sin(hp);
  // q = qz(psi) * qy(theta) * qx(phi), written out.
  return Quat(cp * ct * cf + sp * st * sf, cp * ct * sf - sp * st * cf, cp * st * cf + sp * ct * sf,
              sp * ct * cf - cp * st * sf);
}

Vec3 euler_from_quaternion(const Quat& q) noexcept {
  return euler_from_rotation(q.normalized().toRotationMatrix());
}

Mat3 skew(const Vec3& v) noexcept {
  Mat3 S;
  S << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return S;
}

}  // namespace supertwist::math
