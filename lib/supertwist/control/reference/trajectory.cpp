#include "supertwist/control/reference/trajectory.hpp"

#include <cmath>

#include "supertwist/math/params_check.hpp"

namespace supertwist::control {

HoverTrajectory::HoverTrajectory(const Vec3& position, Scalar yaw)
    : position_(position), yaw_(yaw) {
  for (int i = 0; i < 3; ++i) check::finite("trajectory.position", position(i));
  check::finite("trajectory.yaw", yaw);
}

TrajectoryPoint HoverTrajectory::sample(Scalar) const noexcept {
  TrajectoryPoint p;
  p.position = position_;
  p.yaw = yaw_;
  return p;
}

void CircleParams::validate() const {
  fields::check_fields(*this);
  if (angular_rate == 0.0) throw fields::FieldError("trajectory.angular_rate", "must be non-zero");
}

CircleTrajectory::CircleTrajectory(const Params& p) : p_(p) { p_.validate(); }

TrajectoryPoint CircleTrajectory::sample(Scalar t) const noexcept {
  const Scalar w = p_.angular_rate, r = p_.radius;
  const Scalar c = std::cos(w * t + p_.phase), s = std::sin(w * t + p_.phase);
  TrajectoryPoint out;
  out.position = p_.center + Vec3(r * c, r * s, 0.0);
  out.velocity = Vec3(-r * w * s, r * w * c, 0.0);
  out.acceleration = Vec3(-r * w * w * c, -r * w * w * s, 0.0);
  out.yaw = p_.yaw;
  return out;
}

void LemniscateParams::validate() const { fields::check_fields(*this); }

LemniscateTrajectory::LemniscateTrajectory(const Params& p) : p_(p) {
  p_.validate();
  w_ = 2.0 * kPi / p.period;
}

TrajectoryPoint LemniscateTrajectory::sample(Scalar t) const noexcept {
  const Scalar a = p_.half_width, w = w_;
  const Scalar s1 = std::sin(w * t), c1 = std::cos(w * t);
  const Scalar s2 = std::sin(2.0 * w * t), c2 = std::cos(2.0 * w * t);
  TrajectoryPoint out;
  out.position = p_.center + Vec3(a * s1, 0.5 * a * s2, 0.0);
  out.velocity = Vec3(a * w * c1, a * w * c2, 0.0);
  out.acceleration = Vec3(-a * w * w * s1, -2.0 * a * w * w * s2, 0.0);
  out.yaw = p_.yaw;
  return out;
}

}  // namespace supertwist::control
