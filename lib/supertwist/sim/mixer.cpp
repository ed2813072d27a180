#include "supertwist/sim/mixer.hpp"

#include <cmath>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/scalar_math.hpp"
#include "supertwist/sim/quadrotor_model.hpp"
#include "supertwist/sim/vehicle_params.hpp"

namespace supertwist::sim {

namespace {
constexpr Scalar kRollPitchScale = 0.70710678118654752;  // PX4's X-frame normalisation
}  // namespace

Vec4 MixerOutput::throttle() const noexcept {
  // The same operations in the same order as inverse_thrust_curve() on each motor:
  // 2 t / ((1 - f) + sqrt((1 - f)^2 + 4 f t)), 0 for t = 0.
  const Scalar f = thrust_model_factor;
  const Eigen::Array4d t = rel_thrust.array();
  const Scalar a = 1.0 - f, a2 = a * a, f4 = 4.0 * f;
  const Eigen::Array4d u = (2.0 * t) / (a + (a2 + f4 * t).sqrt());
  return (t > 0.0).select(u, 0.0).max(0.0).min(1.0).matrix();
}

Mixer::Mixer(Scalar thrust_model_factor) : f_(thrust_model_factor) {
  check::in_range("sim.mixer.thrust_model_factor", f_, 0.0, 1.0);
  out_.thrust_model_factor = f_;
}

const MixerOutput& Mixer::mix(Scalar thrust, const Vec3& torque) noexcept {
  out_.saturated_positive.setConstant(false);
  out_.saturated_negative.setConstant(false);
  if (!std::isfinite(thrust) || !torque.allFinite()) {
    out_.rel_thrust.setZero();
    out_.collective = 0.0;
    out_.allocated.setZero();
    return out_;
  }
  const Scalar T = math::clamp(thrust, 0.0, 1.0);
  Vec3 tau;
  for (int a = 0; a < 3; ++a) {
    tau(a) = math::clamp(torque(a), -1.0, 1.0);
    if (torque(a) > 1.0) out_.saturated_positive(a) = true;
    if (torque(a) < -1.0) out_.saturated_negative(a) = true;
  }
  const Vec4 sx = QuadrotorModel::motor_x_sign();
  const Vec4 sy = QuadrotorModel::motor_y_sign();
  const Vec4 sz = QuadrotorModel::motor_yaw_sign();

  // 1. roll/pitch, scaled down if their spread alone exceeds the motors' range.
  Vec4 rp = kRollPitchScale * (tau.x() * sy - tau.y() * sx);
  const Scalar spread = rp.maxCoeff() - rp.minCoeff();
  if (spread > 1.0) {
    const Scalar s = 1.0 / spread;
    rp *= s;
    tau.x() *= s;
    tau.y() *= s;
    for (int a = 0; a < 2; ++a) {
      if (tau(a) > 0.0) out_.saturated_positive(a) = true;
      if (tau(a) < 0.0) out_.saturated_negative(a) = true;
    }
  }
  // 2. shift the collective so that every motor fits (roll/pitch keep priority over thrust).
  Vec4 t = Vec4::Constant(T) + rp;
  const Scalar hi = t.maxCoeff(), lo = t.minCoeff();
  Scalar shift = 0.0;
  if (hi > 1.0)
    shift = 1.0 - hi;
  else if (lo < 0.0)
    shift = -lo;
  t.array() += shift;

  // 3. yaw, clipped to the remaining headroom: 0 <= t_i + s_i yaw <= 1 for every motor.
  Scalar yaw_max = 1.0, yaw_min = -1.0;
  for (int i = 0; i < 4; ++i) {
    if (sz(i) > 0.0) {
      yaw_max = std::min(yaw_max, 1.0 - t(i));
      yaw_min = std::max(yaw_min, -t(i));
    } else {
      yaw_max = std::min(yaw_max, t(i));
      yaw_min = std::max(yaw_min, t(i) - 1.0);
    }
  }
  Scalar yaw = tau.z();
  if (yaw > yaw_max) {
    yaw = std::max(yaw_max, 0.0);
    out_.saturated_positive(2) = true;
  } else if (yaw < yaw_min) {
    yaw = std::min(yaw_min, 0.0);
    out_.saturated_negative(2) = true;
  }
  tau.z() = yaw;
  t += yaw * sz;

  out_.rel_thrust = t.cwiseMax(0.0).cwiseMin(1.0);  // against rounding only (t is finite)
  out_.collective = T + shift;
  out_.allocated = tau;
  return out_;
}

}  // namespace supertwist::sim
