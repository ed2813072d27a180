#include "supertwist/control/position_controller.hpp"

#include <cmath>

#include "supertwist/math/aerodynamics.hpp"
#include "supertwist/math/params_check.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {

SuperTwistingGains SuperTwistingGains::from_d1(Scalar d1) {
  check::positive("d1", d1);
  return {1.5 * std::sqrt(d1), 1.1 * d1};
}

void PositionControllerParams::set_gains_from_d1(const Vec3& d1) {
  for (int i = 0; i < 3; ++i) {
    const SuperTwistingGains g = SuperTwistingGains::from_d1(d1(i));
    k1(i) = g.k1;
    k2(i) = g.k2;
  }
}

void PositionControllerParams::validate() const {
  fields::check_fields(*this);
  if (!(thrust_max_N > thrust_min_N)) {
    throw fields::FieldError(kSection, "thrust_max (" + check::format_value(thrust_max_N) +
                                           ") must be > thrust_min (" +
                                           check::format_value(thrust_min_N) + ")");
  }
}

PositionController::PositionController(const VehicleModel& model, const PositionControllerParams& p)
    : model_(model), p_(p) {
  model_.validate();
  p_.validate();
  if (!(p_.min_vertical_accel < model_.gravity)) {
    throw fields::FieldError(
        fields::full_key(PositionControllerParams::kSection, "min_vertical_accel"),
        check::format_value(p_.min_vertical_accel) + " m/s^2 must be < model.gravity (" +
            check::format_value(model_.gravity) + " m/s^2)");
  }
  tan_max_tilt_ = std::tan(p_.max_tilt_rad);
  reset();
}

ControllerOutput PositionController::hover_command() const noexcept {
  ControllerOutput hover;
  hover.f_nom = model_.gravity;
  hover.f_th_N = math::clamp(model_.mass_kg * model_.gravity, p_.thrust_min_N, p_.thrust_max_N);
  hover.u_W = Vec3(0.0, 0.0, model_.gravity);
  return hover;
}

void PositionController::reset() noexcept {
  w_.setZero();
  out_ = hover_command();
}

bool PositionController::update(const ControllerInput& in, Scalar dt) noexcept {
  return update(in, math::EulerTrig(in.euler), dt);
}

bool PositionController::update(const ControllerInput& in, const math::EulerTrig& trig,
                                Scalar dt) noexcept {
  const TrajectoryPoint& ref = in.reference;
  if (!(dt > 0.0) || !math::all_finite_values(dt, in.x_W, in.v_W, in.euler, ref.position,
                                              ref.velocity, ref.acceleration, ref.yaw, in.v1_N)) {
    return false;
  }
  const Scalar M = model_.mass_kg;
  ControllerOutput out;

  // (10) sliding surfaces.
  const Vec3 e_v = in.v_W - ref.velocity;
  const Vec3 e_x = in.x_W - ref.position;
  out.sigma = e_v + p_.lambda.cwiseProduct(e_x);

  // (12) feed-forward; T_z = D_z + L_z + M g so that f_z carries gravity and lift.
  Vec3 ff =
      ref.acceleration + math::aero_force_W(in.v_W, model_.aero) / M - p_.lambda.cwiseProduct(e_v);
  ff.z() += model_.gravity;

  // (11a) super-twisting law with the integrators of this step.
  Vec3 u;
  for (int i = 0; i < 3; ++i) u(i) = -p_.k1(i) * math::sig(out.sigma(i)) + w_(i) + ff(i);
  const Vec3 u_raw = u;

  // Guard: the thrust can only point up in the body frame; u_z <= 0 would make (13c) divide by
  // zero or flip the vehicle. Keep at least min_vertical_accel upwards.
  if (u.z() < p_.min_vertical_accel) {
    u.z() = p_.min_vertical_accel;
    out.vertical_limited = true;
  }
  // Guard: tilt limit. Scale the horizontal demand so that atan(|u_xy| / u_z) <= max_tilt;
  // altitude keeps priority over horizontal tracking, as in PX4's limitTilt.
  const Scalar u_xy =
      std::sqrt(u.x() * u.x() + u.y() * u.y());  // no hypot: hot path, no overflow risk here
  const Scalar u_xy_max = tan_max_tilt_ * u.z();
  if (u_xy > u_xy_max) {
    const Scalar s = u_xy_max / u_xy;
    u.x() *= s;
    u.y() *= s;
    out.tilt_limited = true;
  }
  out.u_W = u;

  // (13b), (13a).
  out.f_nom = u.norm();
  Scalar f_th = M * out.f_nom;
  if (in.compensation) f_th += in.v1_N;  // = f̂_loss - alpha sig(e_v), see the header
  if (f_th > p_.thrust_max_N || f_th < p_.thrust_min_N) out.thrust_limited = true;
  out.f_th_N = math::clamp(f_th, p_.thrust_min_N, p_.thrust_max_N);

  // (13c), (13d); u_z > 0 and f_nom > 0 by the guards above.
  if (ref.yaw != yaw_cache_) {  // psi_d is usually constant: keep its sine and cosine
    yaw_cache_ = ref.yaw;
    cos_yaw_ = std::cos(ref.yaw);
    sin_yaw_ = std::sin(ref.yaw);
  }
  const Scalar cpsi = cos_yaw_, spsi = sin_yaw_;
  const Scalar theta_d = std::atan((cpsi * u.x() + spsi * u.y()) / u.z());
  const Scalar phi_d = std::asin(math::clamp((spsi * u.x() - cpsi * u.y()) / out.f_nom, -1.0, 1.0));
  out.euler_d = Vec3(phi_d, theta_d, ref.yaw);

  // (14), with the yaw error wrapped so that psi = pi - eps and psi_d = -pi + eps are close.
  Vec3 att_err = in.euler - out.euler_d;
  att_err.z() = math::wrap_pi(att_err.z());
  out.omega_d_B = -p_.lambda_omega * (math::euler_rate_matrix(trig) * att_err);
  for (int i = 0; i < 3; ++i) {
    out.omega_d_B(i) = math::clamp(out.omega_d_B(i), -p_.max_body_rate, p_.max_body_rate);
  }

  out.w = w_;
  if (!math::all_finite_values(out.f_th_N, out.u_W, out.euler_d, out.omega_d_B)) {
    return false;  // never reached for finite input; kept as the last line of defence
  }

  // (11b) integrators, explicit Euler, with anti-windup: an integrator does not move further in
  // the direction of an active limit (it would only wind up and overshoot once the limit clears).
  if (!frozen_) {
    for (int i = 0; i < 3; ++i) {
      const Scalar dw = -dt * p_.k2(i) * math::sign(out.sigma(i));
      bool blocked = false;
      if (i == 2) {
        blocked = (dw > 0 && f_th > p_.thrust_max_N) || (dw < 0 && f_th < p_.thrust_min_N) ||
                  (dw < 0 && out.vertical_limited);
      } else {
        blocked = out.tilt_limited && dw * u_raw(i) > 0;
      }
      if (!blocked) w_(i) = math::clamp(w_(i) + dw, -p_.w_limit, p_.w_limit);
    }
  }
  out_ = out;
  return true;
}

}  // namespace supertwist::control
