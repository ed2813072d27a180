#include "supertwist/control/baselines/cascaded_pid_controller.hpp"

#include <cmath>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {

void CascadedPidParams::validate() const { fields::check_fields(*this); }

CascadedPidController::CascadedPidController(const FaultTolerantControllerParams& shared,
                                             const CascadedPidParams& p)
    : model_(shared.model), p_(p), normalizer_(shared.model, shared.normalizer) {
  model_.validate();
  p_.validate();
  tan_max_tilt_ = std::tan(p_.max_tilt_rad);
  reset();
}

void CascadedPidController::reset() noexcept {
  integral_.setZero();
  prev_v_.setZero();
  accel_filtered_.setZero();
  has_prev_ = false;
  cmd_ = Command{};
  cmd_.thrust_norm = normalizer_.params().hover_thrust;
  cmd_.f_th_N = normalizer_.to_newtons(cmd_.thrust_norm);
  cmd_.compensation = false;
}

bool CascadedPidController::update(const Measurement& y, const TrajectoryPoint& ref, bool,
                                   Scalar dt) noexcept {
  if (!(dt > 0.0) || !math::all_finite_values(dt, y.x_W, y.v_W, y.euler, ref.position, ref.velocity,
                                              ref.acceleration, ref.yaw)) {
    return false;
  }
  const Scalar g = model_.gravity;
  // Position P with velocity feed-forward and PX4's velocity limits.
  Vec3 v_sp = ref.velocity + p_.pos_p.cwiseProduct(ref.position - y.x_W);
  const Scalar v_xy = std::sqrt(v_sp.x() * v_sp.x() + v_sp.y() * v_sp.y());
  if (v_xy > p_.max_vel_xy) v_sp.head<2>() *= p_.max_vel_xy / v_xy;
  v_sp.z() = math::clamp(v_sp.z(), -p_.max_vel_down, p_.max_vel_up);

  // D on the measured acceleration, low-passed (PX4 MPC_VELD_LP), starting from zero.
  if (has_prev_) {
    const Vec3 a_raw = (y.v_W - prev_v_) / dt;
    const Scalar alpha = dt / (dt + 1.0 / (2.0 * kPi * p_.vel_deriv_cutoff_hz));
    accel_filtered_ += alpha * (a_raw - accel_filtered_);
  }
  const Vec3 e_v = v_sp - y.v_W;
  Vec3 a_sp = ref.acceleration + p_.vel_p.cwiseProduct(e_v) + p_.vel_i.cwiseProduct(integral_) -
              p_.vel_d.cwiseProduct(accel_filtered_);

  // Thrust direction from the horizontal demand against gravity, tilt-limited (PX4 limitTilt).
  Vec3 body_z(a_sp.x(), a_sp.y(), g);
  bool tilt_limited = false;
  const Scalar bxy = std::sqrt(body_z.x() * body_z.x() + body_z.y() * body_z.y());
  if (bxy > tan_max_tilt_ * body_z.z()) {
    body_z.head<2>() *= tan_max_tilt_ * body_z.z() / bxy;
    tilt_limited = true;
  }
  body_z.normalize();
  // PX4's hover-thrust normalisation: the vertical demand scaled by hover_thrust / g, divided by
  // the cosine of the tilt so that the vertical component is what was asked for.
  const ThrustNormalizerParams& np = normalizer_.params();
  const Scalar thrust_raw = (a_sp.z() + g) * (np.hover_thrust / g) / body_z.z();
  const Scalar thrust = math::clamp(thrust_raw, np.min_thrust, np.max_thrust);
  const bool sat_high = thrust_raw > np.max_thrust, sat_low = thrust_raw < np.min_thrust;

  // Integrator with PX4-style anti-windup.
  for (int i = 0; i < 3; ++i) {
    bool blocked = false;
    if (i == 2) {
      blocked = (sat_high && e_v.z() > 0) || (sat_low && e_v.z() < 0);
    } else {
      blocked = tilt_limited && e_v(i) * a_sp(i) > 0;
    }
    if (!blocked)
      integral_(i) = math::clamp(integral_(i) + e_v(i) * dt, -p_.integral_limit, p_.integral_limit);
  }

  // Attitude: thrust along body_z with the desired yaw (PX4 bodyzToAttitude), then attitude P.
  const Vec3 y_c(-std::sin(ref.yaw), std::cos(ref.yaw), 0.0);
  Vec3 body_x = y_c.cross(body_z);
  if (body_x.squaredNorm() < 1e-12) body_x = Vec3::UnitX();
  body_x.normalize();
  const Vec3 body_y = body_z.cross(body_x);
  Mat3 R_d;
  R_d.col(0) = body_x;
  R_d.col(1) = body_y;
  R_d.col(2) = body_z;
  const Quat q_d(R_d);
  const Quat q = math::quaternion_from_euler(y.euler);
  Quat q_e = q.conjugate() * q_d;
  if (q_e.w() < 0) q_e.coeffs() *= -1.0;
  Vec3 omega = 2.0 * p_.att_p.cwiseProduct(q_e.vec());
  for (int i = 0; i < 3; ++i) omega(i) = math::clamp(omega(i), -p_.max_body_rate, p_.max_body_rate);

  Command c;
  c.thrust_norm = thrust;
  c.f_th_N = normalizer_.to_newtons(thrust);
  c.euler_d = math::euler_from_rotation(R_d);
  c.omega_d_B = omega;
  c.compensation = false;
  if (!math::all_finite_values(c.f_th_N, c.omega_d_B, c.euler_d)) return false;
  prev_v_ = y.v_W;
  has_prev_ = true;
  cmd_ = c;
  return true;
}

}  // namespace supertwist::control
