#include "supertwist/experiment/closed_loop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/math/params_check.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::experiment {

const char* setpoint_interface_name(SetpointInterface s) noexcept {
  return s == SetpointInterface::kAttitude ? "attitude" : "rates";
}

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
  alarm.validate();
  failsafe.validate();
  fields::check_fields(initial);
  if (initial.motor_thrust_N > sim.vehicle.max_thrust_per_motor_N) {
    throw fields::FieldError("initial.motor_thrust",
                             check::format_value(initial.motor_thrust_N) +
                                 " N exceeds vehicle.motor_max_thrust (" +
                                 check::format_value(sim.vehicle.max_thrust_per_motor_N) + " N)");
  }
  fields::check_fields(*this);
  visit_log_fields(*this, fields::Checker(kLogSection));
  if (controller.normalizer.calibrate_hover_s > 0.0 &&
      controller_kind != control::ControllerKind::kStcSto &&
      controller_kind != control::ControllerKind::kStcOnly) {
    throw fields::FieldError(
        "thrust.calibrate_hover",
        std::string("needs the paper's observer: controller stc-sto or stc-only (not ") +
            control::controller_kind_name(controller_kind) + ")");
  }
}

namespace {
/// The config, validated, with the plant meeting the ground.
ClosedLoopConfig validated(const ClosedLoopConfig& c) {
  c.validate();
  ClosedLoopConfig out = c;
  out.sim.ground.contact = true;
  return out;
}

sim::State resolve_initial_state(const ClosedLoopConfig& c, const control::Trajectory& traj) {
  const InitialState& in = c.initial;
  Vec3 pos = in.position;
  if (pos.hasNaN()) pos = traj.sample(0.0).position;
  const Scalar f = std::isnan(in.motor_thrust_N)
                       ? c.sim.vehicle.mass_kg * c.sim.vehicle.gravity / 4.0
                       : in.motor_thrust_N;
  return sim::make_state(pos, in.velocity, in.euler, in.omega_B, Vec4::Constant(f));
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
      calib_ticks_(std::llround(cfg_.controller.normalizer.calibrate_hover_s *
                                cfg_.sim.rates.controller_hz) *
                   (cfg_.sim.rates.physics_hz / cfg_.sim.rates.controller_hz)),
      mission_ticks_(std::llround(cfg_.duration_s * cfg_.sim.rates.physics_hz)),
      motor_faults_(cfg_.motor_faults.any()) {
  const control::TrajectoryPoint p0 = trajectory.sample(0.0);
  hover_ref_.position = p0.position;
  hover_ref_.yaw = p0.yaw;
  if (calib_ticks_ > 0 && !ctrl_->supports_hover_calibration()) {
    throw std::invalid_argument(std::string("thrust.calibrate_hover: controller ") +
                                control::controller_kind_name(cfg_.controller_kind) +
                                " has no thrust-loss observer to calibrate from");
  }
  if (ctrl_->estimates_thrust_loss()) {
    const Scalar hover_N = cfg_.controller.model.mass_kg * cfg_.controller.model.gravity;
    alarm_.emplace(cfg_.alarm, hover_N);
    margin_.emplace(cfg_.failsafe, hover_N, ctrl_->normalizer().max_newtons(),
                    cfg_.controller.model.gravity);
  }
  reset();
}

void ClosedLoop::reset() {
  sim_.reset(x0_, cfg_.seed);
  ctrl_->reset();
  // The inner loop starts with the controller's initial (hover) command.
  sim_.set_setpoint({ctrl_->command().thrust_norm, Vec3::Zero()});
  ctrl_steps_ = 0;
  finished_ = false;
  calibrator_.reset();
  calibration_.reset();
  settle_.reset();
  // The mission starts at the latest after the estimate's S seconds and S more of settling.
  mission_start_tick_ = 2 * calib_ticks_;
  total_ticks_ = mission_start_tick_ + mission_ticks_;
  if (calib_ticks_ > 0) {
    calibrator_.emplace(cfg_.controller.normalizer.hover_thrust, calibration_seconds(),
                        static_cast<Scalar>(cfg_.sim.rates.controller_hz));
  }
  last_f_loss_ = 0.0;
  if (alarm_) alarm_->reset();
  if (margin_) {
    margin_->reset();
    margin_->set_max_thrust(ctrl_->normalizer().max_newtons());
  }
  descending_ = false;
  log_.alarm_events.clear();
  log_.alarm_events.reserve(alarm_ ? record::FlightLog::kMaxAlarmEvents : 0);
  log_.alarm_detections = 0;
  log_.alarm_false_alarms = 0;
  log_.monitored = alarm_.has_value();
  log_.alarm_enabled = alarm_ && cfg_.alarm.enabled;
  log_.failsafe_enabled = margin_ && cfg_.failsafe.enabled;
  log_.failsafe_time_s = std::numeric_limits<Scalar>::quiet_NaN();
  log_.failsafe_reason = "";
  log_.rows.clear();
  if (log_sink_ == nullptr) {
    const std::int64_t n_ctrl = ctrl_div_.count(mission_ticks_);
    // + 1 for the rounding, + 1 for the row at a crash.
    log_.rows.reserve(
        std::min(kMaxReservedRows, static_cast<std::size_t>(n_ctrl / cfg_.log_decimation + 2)));
  } else {
    log_.rows.shrink_to_fit();
  }
  last_row_t_ = 0.0;
  last_logged_t_ = -std::numeric_limits<Scalar>::infinity();
  logged_rows_ = 0;
  log_.crashed = false;
  log_.crash_time_s = 0.0;
  log_.crash_reason = "";
  log_.crash_z_m = 0.0;
  log_.crash_vz_mps = 0.0;
  log_.landed = false;
  log_.touchdown_time_s = log_.touchdown_speed_mps = log_.touchdown_tilt_rad =
      std::numeric_limits<Scalar>::quiet_NaN();
  climbed_ = false;
  last_throttle_ = ctrl_->command().thrust_norm;
  yaw_ff_.reset();
  last_sample_tick_ = -1;
  if (cfg_.predict && !history_) history_ = std::make_unique<control::CommandHistory>();
  if (history_) history_->clear();
}

Scalar ClosedLoop::send(Scalar throttle, const control::Command& cmd, Scalar yaw_d) noexcept {
  if (cfg_.setpoint == SetpointInterface::kRates) {
    sim_.set_setpoint({throttle, cmd.omega_d_B});
    return 0.0;
  }
  // The yaw-rate feed-forward is the reference's (control/reference/yaw_feed_forward.hpp).
  const Scalar yaw_rate = yaw_ff_.update(yaw_d, ctrl_dt_);
  // Phi_d as the controller computed it, ZYX per (2a): R(Phi_d) = Rz(psi_d) Ry(theta_d) Rx(phi_d).
  sim_.set_attitude_setpoint({throttle, math::quaternion_from_euler(cmd.euler_d), yaw_rate});
  return yaw_rate;
}

bool ClosedLoop::step() noexcept {
  if (!begin_step()) return false;
  sim_.advance();
  return end_step();
}

std::size_t ClosedLoop::step_together(std::span<ClosedLoop* const> loops) noexcept {
  // At most this many at once, on the stack (more are taken in groups).
  constexpr std::size_t kGroup = 16;
  std::size_t running = 0;
  for (std::size_t first = 0; first < loops.size(); first += kGroup) {
    std::array<ClosedLoop*, kGroup> active{};
    std::array<sim::Simulator*, kGroup> sims{};
    std::size_t n = 0;
    for (std::size_t i = first; i < std::min(loops.size(), first + kGroup); ++i) {
      if (!loops[i]->begin_step()) continue;
      active[n] = loops[i];
      sims[n++] = &loops[i]->sim_;
    }
    sim::Simulator::advance_together(std::span<sim::Simulator* const>(sims).first(n));
    for (std::size_t i = 0; i < n; ++i) running += active[i]->end_step() ? 1 : 0;
  }
  return running;
}

bool ClosedLoop::begin_step() noexcept {
  if (finished_) return false;
  const std::int64_t n = sim_.tick();
  const Scalar t = mission_time(n);  // sim_.time() when there is no calibration
  const bool calibrating = n < mission_start_tick_;
  step_calibrating_ = calibrating;

  if (motor_faults_ && !calibrating)
    sim_.set_motor_effectiveness(cfg_.motor_faults.effectiveness(t));
  sim_.sample_sensors();

  if (calibrating && ctrl_div_.fires(n)) {
    calibration_step(n);
  } else if (ctrl_div_.fires(n)) {
    // On failure the last command is kept.
    const control::Measurement y = measure();
    const control::TrajectoryPoint ref = reference(t, y);
    const bool comp = descending_ || cfg_.compensation.active(t);
    const std::int64_t now_ns = sim_ns(n);
    if (history_ && history_->size() > 0) {
      control::PredictionRequest pr;
      pr.sample = y;
      pr.sample_ns = sim_ns(sim_.measurement().sample_tick);
      pr.until_ns = now_ns;  // in process a command acts at once
      pr.f_loss_N = ctrl_->estimates_thrust_loss() ? ctrl_->command().f_loss_hat_N : 0.0;
      if (!std::isfinite(pr.f_loss_N)) pr.f_loss_N = 0.0;
      pr.attitude_gain = cfg_.sim.attitude.p_gain;  // the vehicle's attitude loop, as simulated
      const control::Measurement y_pred =
          control::predict_state(cfg_.controller.model, pr, *history_);
      control::Measurement y_obs = y;
      y_obs.age_s = 0.0;  // the observer steps at the sample's instant
      // The command in effect then: sent before the sample's tick (one sent at it acts after).
      ctrl_->update(y_obs, history_->at(pr.sample_ns - 1)->f_th_N, y_pred, ref, comp, ctrl_dt_);
    } else {
      ctrl_->update(y, ref, comp, ctrl_dt_);
    }
    const control::Command& cmd = ctrl_->command();
    const fault::InjectedCommand inj = fault::inject_command_fault(
        cfg_.fault, t, cmd, ctrl_->normalizer(), cfg_.sim.vehicle.mass_kg);
    const Scalar f_loss_cmd = inj.f_loss_N;
    const Scalar throttle = inj.throttle;
    const Scalar yaw_rate = send(throttle, cmd, ref.yaw);
    if (history_) {  // what was sent, as sent
      control::SentCommand sent;
      sent.t_ns = now_ns;
      sent.f_th_N = ctrl_->normalizer().to_newtons(throttle) + f_loss_cmd;  // before the fault
      sent.omega_B = cmd.omega_d_B;
      sent.attitude = cfg_.setpoint == SetpointInterface::kAttitude;
      if (sent.attitude) sent.q_WB_d = math::quaternion_from_euler(cmd.euler_d);
      sent.yaw_rate = yaw_rate;
      history_->push(sent);
    }

    Scalar f_loss = f_loss_cmd;
    if (motor_faults_) {  // body-z force deficit of the per-motor loss: sum_i Δk_i F_i
      f_loss += (Vec4::Ones() - sim_.plant_input().motor_effectiveness).dot(sim_.motor_thrust());
    }
    last_f_loss_ = f_loss;
    last_throttle_ = throttle;
    const bool fault_active =
        cfg_.fault.active(t) || (motor_faults_ && cfg_.motor_faults.active(t));
    monitor(t, fault_active);
    const bool logged = ctrl_steps_ % cfg_.log_decimation == 0;
    if (logged || step_sink_ != nullptr) {
      emit_row(t, ref, throttle, f_loss, fault_active, comp, true, logged);
    }
    ++ctrl_steps_;
  }

  return true;
}

bool ClosedLoop::end_step() noexcept {
  if (check_end() || sim_.tick() >= total_ticks_) finished_ = true;
  if (step_calibrating_ && !finished_ && sim_.tick() == calib_ticks_) finish_calibration();
  return !finished_;
}

control::TrajectoryPoint ClosedLoop::reference(Scalar t, const control::Measurement& y) noexcept {
  if (!descending_) return traj_->sample(t);
  const Scalar height = y.x_W.z() - cfg_.sim.ground.height_m;
  control::descend(descent_, margin_->descent_speed(height),
                   cfg_.sim.ground.height_m - control::kDescentTargetBelowGroundM, ctrl_dt_);
  return descent_;
}

void ClosedLoop::monitor(Scalar t, bool fault_active) noexcept {
  const control::Command& cmd = ctrl_->command();
  if (alarm_) {
    const control::AlarmState& a = alarm_->update(cmd.f_loss_hat_N, ctrl_dt_);
    log_.note_alarm(t, a.detected, a.cleared, a.size, fault_active);  // reserved in reset()
  }
  if (!margin_ || descending_) return;
  if (margin_->update(ctrl_->watched_loss_N(), cmd.f_th_N, ctrl_dt_)) {
    descending_ = true;
    log_.failsafe_time_s = t;
    log_.failsafe_reason = control::failsafe_reason_name(margin_->reason());
    // From where the vehicle is (as measured), at rest horizontally, its yaw held.
    const control::Measurement y = to_measurement(sim_.measurement());
    descent_ = control::TrajectoryPoint{};
    descent_.position = y.x_W;
    descent_.yaw = traj_->sample(t).yaw;
  }
}

control::Measurement ClosedLoop::measure() noexcept {
  const sim::SensorReadout readout = sim_.measurement();
  control::Measurement y = to_measurement(readout);
  y.fresh = readout.sample_tick != last_sample_tick_;
  last_sample_tick_ = readout.sample_tick;
  return y;
}

void ClosedLoop::calibration_step(std::int64_t n) noexcept {
  const control::Measurement y = measure();
  ctrl_->update(y, hover_ref_, true, ctrl_dt_);
  const control::Command& cmd = ctrl_->command();
  send(cmd.thrust_norm, cmd, hover_ref_.yaw);
  last_f_loss_ = 0.0;
  last_throttle_ = cmd.thrust_norm;
  if (n < calib_ticks_) {  // the estimate's hover
    calibrator_->add(static_cast<Scalar>(n) * sim_.dt(), cmd.f_th_N, ctrl_->compensated_loss_N());
    return;
  }
  // Accepted: holding trajectory(0) on the new normaliser until the altitude has settled; the
  // mission then starts at the next controller step.
  if (settle_.update(y.x_W.z() - hover_ref_.position.z(), y.v_W.z(), ctrl_dt_)) {
    const std::int64_t per_step = cfg_.sim.rates.physics_hz / cfg_.sim.rates.controller_hz;
    mission_start_tick_ = n + per_step;
    total_ticks_ = mission_start_tick_ + mission_ticks_;
    calibration_->settled = true;
    calibration_->settle_seconds =
        static_cast<Scalar>(mission_start_tick_ - calib_ticks_) / cfg_.sim.rates.physics_hz;
  }
}

void ClosedLoop::finish_calibration() noexcept {
  control::HoverCalibrationResult r = calibrator_->finish();
  if (r.accepted && !ctrl_->recalibrate_hover(r.hover_thrust)) {
    r.accepted = false;  // not reached: the estimate is in (0, 1)
    r.refusal = control::HoverRefusal::kOutOfRange;
  }
  if (!r.accepted) finished_ = true;  // refused: nothing of the mission is flown
  if (r.accepted && margin_) margin_->set_max_thrust(ctrl_->normalizer().max_newtons());
  r.settle_seconds = calibration_seconds();  // until it settles sooner (calibration_step)
  calibration_ = r;
}

bool ClosedLoop::check_end() noexcept {
  const sim::State& x = sim_.state();
  const sim::Touchdown& td = sim_.last_touchdown();
  const bool touched = td.tick == sim_.tick();  // in the step just flown
  const char* reason = nullptr;
  const bool finite = std::isfinite(x.sum());  // a NaN or inf anywhere poisons the sum
  if (!finite)
    reason = "non-finite state";
  else if (touched && td.hard)
    reason = "hit the ground";  // too fast or too tilted to land
  else if (sim_.cos_tilt() < 0.0)
    reason = "tipped over (tilt > 90 deg)";
  if (reason == nullptr) {
    // A landing ends the flight once the vehicle has flown (climbed kLiftOffClearance above the
    // ground since it last rested there); coming back down from less is a hop, and it rests.
    if (!sim_.on_ground() && x(sim::kPos + 2) > cfg_.sim.ground.height_m + kLiftOffClearance) {
      climbed_ = true;
    }
    if (!(touched && climbed_)) {
      if (sim_.on_ground()) climbed_ = false;
      return false;
    }
  }
  const Scalar t = mission_time(sim_.tick());
  if (touched) {
    log_.touchdown_time_s = t;
    log_.touchdown_speed_mps = td.speed_mps;
    log_.touchdown_tilt_rad = td.tilt_rad;
  }
  if (reason == nullptr) {
    log_.landed = true;
  } else {
    log_.crashed = true;
    log_.crash_time_s = t;
    log_.crash_reason = reason;
    log_.crash_z_m = finite ? x(sim::kPos + 2) : std::numeric_limits<Scalar>::quiet_NaN();
    log_.crash_vz_mps = finite ? x(sim::kVel + 2) : std::numeric_limits<Scalar>::quiet_NaN();
  }
  if (reason == nullptr) reason = "touched down";  // for the calibration's refusal below
  // The last row, at the crash instant (a non-finite state is not logged: the log stays finite).
  // Each consumer gets it unless its last row is already at this instant.
  if (calib_ticks_ > 0 && calibration_ && sim_.tick() <= mission_start_tick_) {
    return true;  // while settling after the calibration: no row (the mission has not started)
  }
  if (calib_ticks_ > 0 && !calibration_) {  // during the calibration hover: no row
    control::HoverCalibrationResult r = calibrator_->finish();
    r.accepted = false;
    r.refusal = control::HoverRefusal::kCrashed;
    r.detail = reason;
    calibration_ = r;
    return true;
  }
  const bool to_log = finite && last_logged_t_ < t;
  const bool to_steps = finite && step_sink_ != nullptr && (ctrl_steps_ == 0 || last_row_t_ < t);
  if (to_log || to_steps) {
    emit_row(t, descending_ ? descent_ : traj_->sample(t), last_throttle_, last_f_loss_,
             cfg_.fault.active(t) || (motor_faults_ && cfg_.motor_faults.active(t)),
             descending_ || cfg_.compensation.active(t), to_steps, to_log);
  }
  return true;
}

void ClosedLoop::emit_row(Scalar t, const control::TrajectoryPoint& ref, Scalar throttle,
                          Scalar f_loss, bool fault_active, bool comp_active, bool step,
                          bool logged) noexcept {
  const sim::State& s = sim_.state();
  const record::LogRow row =
      make_log_row(t, s.segment<3>(sim::kPos), s.segment<3>(sim::kVel), sim_.euler(),
                   s.segment<3>(sim::kOmega), ref, ctrl_->command(), throttle, f_loss, fault_active,
                   comp_active, alarm_ && alarm_->state().raised);
  last_row_t_ = t;
  if (step && step_sink_ != nullptr) step_sink_->on_row(row);
  if (!logged) return;
  last_logged_t_ = t;
  ++logged_rows_;
  if (log_sink_ != nullptr) {
    log_sink_->on_row(row);
  } else {
    log_.rows.push_back(row);  // capacity reserved in reset() (up to kMaxReservedRows)
  }
}

record::FlightLog ClosedLoop::run() {
  reset();
  while (step()) {
  }
  return take_log();
}

record::FlightLog ClosedLoop::take_log() noexcept {
  record::FlightLog out = std::move(log_);
  log_ = record::FlightLog{};
  return out;
}

}  // namespace supertwist::experiment
