#include "supertwist/control/thrust_loss_observer.hpp"

#include <cmath>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {

ObserverParams ObserverParams::from_fault_rate_bound(Scalar f1_bar) {
  check::positive("observer.f1_bar", f1_bar);
  ObserverParams base;
  base.alpha = 1.5 * std::sqrt(f1_bar);
  base.beta = 1.1 * f1_bar;
  return base;
}

void ObserverParams::validate() const { fields::check_fields(*this); }

ThrustLossObserver::ThrustLossObserver(const VehicleModel& model, const ObserverParams& params)
    : model_(model), params_(params) {
  model_.validate();
  params_.validate();
  v1_limit_ = params_.v1_limit_ratio * model_.mass_kg * model_.gravity;
}

void ThrustLossObserver::reset() noexcept {
  initialized_ = false;
  out_ = ObserverOutput{};
  v_hat_ = v1_ = a_known_ = 0.0;
}

Scalar ThrustLossObserver::known_acceleration_z(const VehicleModel& m, const ObserverInput& in,
                                                const math::EulerTrig& trig,
                                                Scalar* v_z_B) noexcept {
  const Mat3 R_WB = math::rotation_from_euler(trig);
  const Vec3 v_B = R_WB.transpose() * in.v_W;
  const Vec3 aero_B = math::aero_force_B(R_WB, in.v_W, m.aero);  // D^B + L^B
  if (v_z_B != nullptr) *v_z_B = v_B.z();
  // (4): q v_x^B - p v_y^B - (D_z^B + L_z^B)/M - C_theta C_phi g. R(2,2) = C_theta C_phi.
  return in.omega_B.y() * v_B.x() - in.omega_B.x() * v_B.y() - aero_B.z() / m.mass_kg -
         R_WB(2, 2) * m.gravity;
}

bool ThrustLossObserver::update(const ObserverInput& in, Scalar dt) noexcept {
  return update(in, math::EulerTrig(in.euler), dt);
}

bool ThrustLossObserver::update(const ObserverInput& in, const math::EulerTrig& trig,
                                Scalar dt) noexcept {
  if (!(dt > 0.0) || !math::all_finite_values(dt, in.v_W, in.euler, in.omega_B, in.f_th_N))
    return false;
  const Scalar M = model_.mass_kg;
  Scalar v_z_B = 0.0;
  const Scalar a_known = known_acceleration_z(model_, in, trig, &v_z_B);

  Scalar v_hat = v_hat_;
  Scalar v1 = v1_;
  if (!initialized_) {
    v_hat = v_z_B;
    v1 = params_.initial_loss_N;
  } else {
    // Step 1: explicit Euler of (7) and (8b), right-hand sides frozen at step k-1.
    v_hat += dt * (a_known_ + (in.f_th_N - out_.f_loss_hat_N) / M);
    v1 = math::clamp(v1 + dt * params_.beta * math::sign(out_.e_v_Ns), -v1_limit_, v1_limit_);
  }
  // Steps 2-3: innovation and estimate (8a).
  const Scalar e_v = M * (v_hat - v_z_B);
  const Scalar f_hat = params_.alpha * math::sig(e_v) + v1;
  if (!std::isfinite(e_v) || !std::isfinite(f_hat)) return false;  // keeps the last estimate

  v_hat_ = v_hat;
  v1_ = v1;
  a_known_ = a_known;  // Step 4.
  initialized_ = true;
  out_.e_v_Ns = e_v;
  out_.f_loss_hat_N = f_hat;
  out_.v1_N = v1;
  out_.v_hat_z = v_hat;
  return true;
}

}  // namespace supertwist::control
