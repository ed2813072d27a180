#include "supertwist/sim/closed_loop.hpp"

#include <cmath>

#include "supertwist/control/inertial_sto_controller.hpp"
#include "supertwist/control/params_check.hpp"
#include "supertwist/math/rotation.hpp"

namespace supertwist::sim {

void ClosedLoopConfig::validate() const {
  sim.validate();
  controller.model.validate();
  controller.observer.validate();
  controller.controller.validate();
  controller.normalizer.validate();
  pid.validate();
  fault.validate();
  compensation.validate();
  motor_faults.validate();
  for (int i = 0; i < 3; ++i) {
    if (!std::isnan(initial.position(i))) check::finite("initial.position", initial.position(i));
    check::finite("initial.velocity", initial.velocity(i));
    check::finite("initial.euler", initial.euler(i));
    check::finite("initial.omega", initial.omega_B(i));
  }
  if (!std::isnan(initial.motor_thrust_N)) {
    check::in_range("initial.motor_thrust", initial.motor_thrust_N, 0.0, sim.vehicle.max_thrust_per_motor_N);
  }
  check::in_range("duration", duration_s, 1e-6, 1e6);
  check::in_range("log_decimation", log_decimation, 1.0, 1e9);
}

namespace {
const ClosedLoopConfig& validated(const ClosedLoopConfig& c) {
  c.validate();
  return c;
}

State resolve_initial_state(const ClosedLoopConfig& c, const control::Trajectory& traj) {
  const InitialState& in = c.initial;
  Vec3 pos = in.position;
  if (pos.hasNaN()) pos = traj.sample(0.0).position;
  const Scalar f = std::isnan(in.motor_thrust_N)
                       ? c.sim.vehicle.mass_kg * c.sim.vehicle.gravity / 4.0
                       : in.motor_thrust_N;
  return make_state(pos, in.velocity, in.euler, in.omega_B, Vec4::Constant(f));
}
}  // namespace

ClosedLoop::ClosedLoop(const ClosedLoopConfig& cfg, const control::Trajectory& trajectory)
    : cfg_(validated(cfg)),
      traj_(&trajectory),
      x0_(resolve_initial_state(cfg_, trajectory)),
      sim_(cfg_.sim, x0_, cfg_.seed),
      ctrl_(control::make_outer_loop_controller(cfg_.controller_kind, cfg_.controller, cfg_.pid)),
      ctrl_div_(cfg_.sim.rates.controller_hz, cfg_.sim.rates.physics_hz),
      ctrl_dt_(1.0 / cfg_.sim.rates.controller_hz),
      total_ticks_(std::llround(cfg_.duration_s * cfg_.sim.rates.physics_hz)),
      motor_faults_(cfg_.motor_faults.any()) {
  reset();
}

void ClosedLoop::reset() {
  sim_.reset(x0_, cfg_.seed);
  ctrl_->reset();
  // The inner loop starts with the controller's initial (hover) command.
  sim_.set_setpoint({ctrl_->command().thrust_norm, Vec3::Zero()});
  ctrl_steps_ = 0;
  finished_ = false;
  last_f_loss_ = 0.0;
  log_.rows.clear();
  const std::int64_t n_ctrl = ctrl_div_.count(total_ticks_);
  log_.rows.reserve(static_cast<std::size_t>(n_ctrl / cfg_.log_decimation + 1));
  log_.crashed = false;
  log_.crash_time_s = 0.0;
  log_.crash_reason = "";
}

bool ClosedLoop::step() noexcept {
  if (finished_) return false;
  const std::int64_t n = sim_.tick();
  const Scalar t = sim_.time();

  if (motor_faults_) sim_.set_motor_effectiveness(cfg_.motor_faults.effectiveness(t));
  sim_.sample_sensors();

  if (ctrl_div_.fires(n)) {
    const control::TrajectoryPoint ref = traj_->sample(t);
    const bool comp = cfg_.compensation.active(t);
    ctrl_->update(sim_.measurement(), ref, comp, ctrl_dt_);  // on failure the last command is kept
    const control::Command& cmd = ctrl_->command();
    const Scalar mass = cfg_.sim.vehicle.mass_kg;
    const Scalar f_loss_cmd = cfg_.fault.loss_N(t, cmd.f_th_N, mass);
    const Scalar throttle = ctrl_->normalizer().normalize(cmd.f_th_N - f_loss_cmd);
    sim_.set_setpoint({throttle, cmd.omega_d_B});

    Scalar f_loss = f_loss_cmd;
    if (motor_faults_) {  // body-z force deficit of the per-motor loss: sum_i Δk_i F_i
      f_loss += (Vec4::Ones() - sim_.plant_input().motor_effectiveness).dot(sim_.motor_thrust());
    }
    last_f_loss_ = f_loss;
    if (ctrl_steps_ % cfg_.log_decimation == 0) {
      const bool fault_active = cfg_.fault.active(t) || (motor_faults_ && cfg_.motor_faults.active(t));
      log_row(t, ref, throttle, f_loss, fault_active, comp);
    }
    ++ctrl_steps_;
  }

  sim_.advance();
  if (check_crash() || sim_.tick() >= total_ticks_) finished_ = true;
  return !finished_;
}

bool ClosedLoop::check_crash() noexcept {
  const State& x = sim_.state();
  const char* reason = nullptr;
  if (!std::isfinite(x.sum())) reason = "non-finite state";  // a NaN or inf anywhere poisons the sum
  else if (x(kPos + 2) < -0.5) reason = "below ground";
  else if (sim_.cos_tilt() < 0.0) reason = "tilt > 90 deg";
  if (reason == nullptr) return false;
  log_.crashed = true;
  log_.crash_time_s = sim_.time();
  log_.crash_reason = reason;
  return true;
}

void ClosedLoop::log_row(Scalar t, const control::TrajectoryPoint& ref, Scalar throttle, Scalar f_loss,
                         bool fault_active, bool comp_active) noexcept {
  const State& s = sim_.state();
  const control::Command& cmd = ctrl_->command();
  const Vec3 eul = sim_.euler();
  LogRow r;
  r.t = t;
  r.x = s(kPos);
  r.y = s(kPos + 1);
  r.z = s(kPos + 2);
  r.vx = s(kVel);
  r.vy = s(kVel + 1);
  r.vz = s(kVel + 2);
  r.phi = eul.x();
  r.theta = eul.y();
  r.psi = eul.z();
  r.p = s(kOmega);
  r.q = s(kOmega + 1);
  r.r = s(kOmega + 2);
  r.xd = ref.position.x();
  r.yd = ref.position.y();
  r.zd = ref.position.z();
  r.ex = r.x - r.xd;
  r.ey = r.y - r.yd;
  r.ez = r.z - r.zd;
  r.f_th = cmd.f_th_N;
  r.throttle = throttle;
  r.f_loss = f_loss;
  r.f_loss_hat = cmd.f_loss_hat_N;
  r.dk_hat = cmd.dk_hat;
  r.e_v = cmd.e_v_N;
  r.phi_d = cmd.euler_d.x();
  r.theta_d = cmd.euler_d.y();
  r.psi_d = cmd.euler_d.z();
  r.p_d = cmd.omega_d_B.x();
  r.q_d = cmd.omega_d_B.y();
  r.r_d = cmd.omega_d_B.z();
  r.fault_active = fault_active ? 1.0 : 0.0;
  r.comp_active = comp_active ? 1.0 : 0.0;
  log_.rows.push_back(r);  // capacity reserved in reset(): never reallocates
}

FlightLog ClosedLoop::run() {
  reset();
  while (step()) {
  }
  FlightLog out = std::move(log_);
  log_ = FlightLog{};
  return out;
}

}  // namespace supertwist::sim
