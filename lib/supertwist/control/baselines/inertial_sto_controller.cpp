#include "supertwist/control/baselines/inertial_sto_controller.hpp"

#include <cmath>

#include "supertwist/math/aerodynamics.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {

InertialDisturbanceObserver::InertialDisturbanceObserver(const VehicleModel& model,
                                                         const ObserverParams& p)
    : model_(model), p_(p) {
  model_.validate();
  p_.validate();
  v1_limit_ = p_.v1_limit_ratio * model_.mass_kg * model_.gravity;
}

void InertialDisturbanceObserver::reset() noexcept {
  initialized_ = false;
  v_hat_.setZero();
  v1_.setZero();
  d_hat_.setZero();
  e_.setZero();
  a_known_.setZero();
}

bool InertialDisturbanceObserver::update(const Vec3& v_W, const Vec3& euler, Scalar f_th_N,
                                         Scalar dt) noexcept {
  if (!(dt > 0.0) || !math::all_finite_values(dt, v_W, euler, f_th_N)) return false;
  const Scalar M = model_.mass_kg;
  Vec3 v_hat = v_hat_, v1 = v1_;
  if (!initialized_) {
    v_hat = v_W;
    v1.setZero();
  } else {
    // Explicit Euler, right-hand side frozen at step k-1 (thrust along the attitude of k-1).
    v_hat += dt * (a_known_ + (thrust_dir_ * f_th_N - d_hat_) / M);
    for (int i = 0; i < 3; ++i) {
      v1(i) = math::clamp(v1(i) + dt * p_.beta * math::sign(e_(i)), -v1_limit_, v1_limit_);
    }
  }
  const Vec3 e = M * (v_hat - v_W);
  Vec3 d;
  for (int i = 0; i < 3; ++i) d(i) = p_.alpha * math::sig(e(i)) + v1(i);
  if (!math::all_finite_values(e, d)) return false;
  const Mat3 R = math::rotation_from_euler(euler);
  v_hat_ = v_hat;
  v1_ = v1;
  e_ = e;
  d_hat_ = d;
  thrust_dir_ = R.col(2);
  a_known_ = -math::aero_force_W(v_W, model_.aero) / M - Vec3(0.0, 0.0, model_.gravity);
  initialized_ = true;
  return true;
}

InertialStoController::InertialStoController(const FaultTolerantControllerParams& p)
    : observer_(p.model, p.observer),
      controller_(p.model, p.controller),
      normalizer_(p.model, p.normalizer) {
  reset();
}

void InertialStoController::reset() noexcept {
  observer_.reset();
  controller_.reset();
  cmd_ = Command{};
  cmd_.f_th_N = controller_.hover_command().f_th_N;
  cmd_.thrust_norm = normalizer_.normalize(cmd_.f_th_N);
}

bool InertialStoController::update(const Measurement& y, const TrajectoryPoint& ref,
                                   bool compensation, Scalar dt) noexcept {
  return update(y, cmd_.f_th_N, y, ref, compensation, dt);
}

bool InertialStoController::update(const Measurement& y_observer, Scalar observer_thrust_N,
                                   const Measurement& y, const TrajectoryPoint& ref,
                                   bool compensation, Scalar dt) noexcept {
  if (!observer_.update(y_observer.v_W, y_observer.euler, observer_thrust_N, dt)) return false;
  ControllerInput in;
  in.x_W = y.x_W;
  in.v_W = y.v_W;
  in.euler = y.euler;
  in.reference = ref;
  // The compensation (header): M u + v1, i.e. the reference acceleration shifted by v1 / M, which
  // (12) carries into u; the paper's body-z compensation of (13a) stays off.
  if (compensation)
    in.reference.acceleration += observer_.integral_N() / controller_.model().mass_kg;
  in.compensation = false;
  if (!controller_.update(in, dt)) return false;
  const ControllerOutput& u = controller_.output();
  const Mat3 R = math::rotation_from_euler(y_observer.euler);
  Command c;
  c.f_th_N = u.f_th_N;
  c.thrust_norm = normalizer_.normalize(u.f_th_N);
  c.euler_d = u.euler_d;
  c.omega_d_B = u.omega_d_B;
  c.f_loss_hat_N = (R.transpose() * observer_.estimate_N()).z();  // renormalised to body z
  c.e_v_Ns = (R.transpose() * observer_.innovation()).z();
  c.dk_hat = std::abs(c.f_th_N) < 1e-6 ? 0.0 : c.f_loss_hat_N / c.f_th_N;
  c.compensation = compensation;
  if (!std::isfinite(c.f_loss_hat_N) || !std::isfinite(c.dk_hat)) return false;
  cmd_ = c;
  return true;
}

}  // namespace supertwist::control
