#include "supertwist/sim/attitude_controller.hpp"

#include <algorithm>
#include <cmath>

#include "supertwist/math/scalar_math.hpp"

namespace supertwist::sim {

void AttitudeControllerParams::validate() const { fields::check_fields(*this); }

namespace {

/// q scaled to unit norm without overflow (any finite q but zero); false if that is impossible.
bool unit(const Quat& q, Quat& out) noexcept {
  Vec4 c = q.coeffs();
  if (!c.allFinite()) return false;
  const Scalar m = c.cwiseAbs().maxCoeff();
  if (!(m > 0.0)) return false;
  c /= m;  // now the largest component is 1: the norm cannot overflow or vanish
  c /= c.norm();
  out.coeffs() = c;
  return true;
}

/// The same rotation with w >= 0 (PX4's canonical form).
Quat canonical(const Quat& q) noexcept {
  return q.w() < 0.0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

}  // namespace

AttitudeController::AttitudeController(const AttitudeControllerParams& p) : p_(p) {
  p_.validate();
  gain_ = p_.p_gain;
  // PX4: the yaw gain is divided by the weight, so that after the weighting of step 2 a pure yaw
  // error is corrected at MC_YAW_P.
  if (p_.yaw_weight > 1e-4) gain_.z() /= p_.yaw_weight;
}

Vec3 AttitudeController::update(const Quat& q_WB, const Quat& q_WB_d,
                                Scalar yaw_rate_ff) const noexcept {
  Quat q, qd;
  if (!unit(q_WB, q) || !unit(q_WB_d, qd)) return Vec3::Zero();

  // 1. Reduced attitude: turn the thrust axis by the shortest world-frame rotation.
  const Vec3 e_z = q * Vec3::UnitZ();
  const Vec3 e_z_d = qd * Vec3::UnitZ();
  const Scalar c = std::clamp(e_z.dot(e_z_d), -1.0, 1.0);
  Quat q_red = qd;  // thrust axes (nearly) opposite: no shortest rotation, take q_d as it is
  // (1 + c) = 2 cos^2(angle / 2): the rotation is closer than about 0.5 deg to a half turn
  // below 4e-5.
  if (1.0 + c > 4e-5) {
    const Vec3 axis = e_z.cross(e_z_d);                // sin(angle) times the unit axis
    Quat turn(1.0 + c, axis.x(), axis.y(), axis.z());  // 2 cos(angle/2) times the unit quaternion
    turn.normalize();
    q_red = turn * q;
  }

  // 2. Yaw weight: the rest of the rotation is about the body z axis; keep yaw_weight of it.
  Quat q_mix = canonical(q_red.conjugate() * qd);
  const Scalar w = std::clamp(q_mix.w(), -1.0, 1.0);
  const Scalar z = std::clamp(q_mix.z(), -1.0, 1.0);
  const Scalar k = p_.yaw_weight;
  const Quat q_aim = q_red * Quat(std::cos(k * std::acos(w)), 0.0, 0.0, std::sin(k * std::asin(z)));

  // 3. Error and proportional law.
  const Quat q_e = canonical(q.conjugate() * q_aim);
  Vec3 rate = (2.0 * q_e.vec()).cwiseProduct(gain_);

  // 4. Yaw-rate feed-forward: the world z axis in the body, times the world yaw rate.
  if (std::isfinite(yaw_rate_ff)) rate += (q.conjugate() * Vec3::UnitZ()) * yaw_rate_ff;

  // 5. Rate limits.
  for (int a = 0; a < 3; ++a)
    rate(a) = math::clamp(rate(a), -p_.rate_max_radps(a), p_.rate_max_radps(a));
  return rate;
}

}  // namespace supertwist::sim
