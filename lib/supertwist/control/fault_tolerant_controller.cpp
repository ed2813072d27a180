#include "supertwist/control/fault_tolerant_controller.hpp"

#include <cmath>

namespace supertwist::control {

FaultTolerantController::FaultTolerantController(const FaultTolerantControllerParams& p)
    : observer_(p.model, p.observer),
      controller_(p.model, p.controller),
      normalizer_(p.model, p.normalizer) {
  cmd_ = hover_command();
}

Command FaultTolerantController::hover_command() const noexcept {
  Command c;
  c.f_th_N = controller_.hover_command().f_th_N;
  c.thrust_norm = normalizer_.normalize(c.f_th_N);
  return c;
}

void FaultTolerantController::reset() noexcept {
  observer_.reset();
  controller_.reset();
  cmd_ = hover_command();
}

bool FaultTolerantController::recalibrate_hover(Scalar hover_thrust) noexcept {
  const Scalar old_scale = normalizer_.scale();
  if (!normalizer_.set_hover_thrust(hover_thrust)) return false;
  cmd_.f_th_N *= old_scale / normalizer_.scale();
  // The loss the observer and the altitude integrator were compensating is in the normaliser now.
  observer_.reset();
  controller_.reset_vertical_integrator();
  return true;
}

bool FaultTolerantController::update(const Measurement& y, const TrajectoryPoint& ref,
                                     bool compensation, Scalar dt) noexcept {
  return update(y, cmd_.f_th_N, y, ref, compensation, dt);
}

bool FaultTolerantController::update(const Measurement& y_observer, Scalar observer_thrust_N,
                                     const Measurement& y_control, const TrajectoryPoint& ref,
                                     bool compensation, Scalar dt) noexcept {
  const Measurement& yo = y_observer;
  const math::EulerTrig trig(yo.euler);  // shared by (4)/(7) and (14) on one measurement
  const ObserverInput obs_in{yo.v_W, yo.euler, yo.omega_B, observer_thrust_N, yo.age_s, yo.fresh};
  if (!observer_.update(obs_in, trig, dt)) return false;
  const ObserverOutput& est = observer_.output();

  const Measurement& y = y_control;
  const bool same = &y_control == &y_observer;
  ControllerInput ctl_in;
  ctl_in.x_W = y.x_W;
  ctl_in.v_W = y.v_W;
  ctl_in.euler = y.euler;
  ctl_in.reference = ref;
  ctl_in.v1_N = est.compensated_N;
  ctl_in.compensation = compensation;
  if (!(same ? controller_.update(ctl_in, trig, dt)
             : controller_.update(ctl_in, math::EulerTrig(y.euler), dt))) {
    return false;
  }
  const ControllerOutput& u = controller_.output();

  cmd_.f_th_N = u.f_th_N;
  cmd_.thrust_norm = normalizer_.normalize(u.f_th_N);
  cmd_.euler_d = u.euler_d;
  cmd_.omega_d_B = u.omega_d_B;
  cmd_.f_loss_hat_N = est.f_loss_hat_N;
  cmd_.e_v_Ns = est.e_v_Ns;
  cmd_.dk_hat = std::abs(u.f_th_N) < 1e-6 ? 0.0 : est.f_loss_hat_N / u.f_th_N;
  cmd_.compensation = compensation;
  return true;
}

}  // namespace supertwist::control
