#include "supertwist/sim/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "supertwist/math/rotation.hpp"
#include "supertwist/sim/plant_batch.hpp"

namespace supertwist::sim {

void SimulatorParams::validate() const {
  vehicle.validate();
  rate.validate();
  attitude.validate();
  sensors.validate();
  rates.validate();
  wind.validate();
  ground.validate();
  battery.validate();
  Mocap::check_latency(sensors.mocap, rates.physics_hz, rates.mocap_hz);
  // A motor lag shorter than the RK4 step is stiff: the step diverges (0.0001 s at 1000 Hz gave
  // a non-finite state at once).
  if (vehicle.motor_time_constant_s < rates.physics_dt()) {
    throw fields::FieldError("vehicle.motor_time_constant",
                             check::format_value(vehicle.motor_time_constant_s) +
                                 " s is shorter than a physics step (" +
                                 check::format_value(rates.physics_dt()) + " s at rates.physics " +
                                 std::to_string(rates.physics_hz) + " Hz; allowed at least that)");
  }
}

namespace {
const SimulatorParams& validated(const SimulatorParams& p) {
  p.validate();
  return p;
}
}  // namespace

Simulator::Simulator(const SimulatorParams& p, const State& x0, std::uint64_t seed)
    : p_(validated(p)),
      model_(p_.vehicle),
      rate_(p_.rate),
      att_(p_.attitude),
      mixer_(p_.vehicle.thrust_model_factor),
      mocap_(p_.sensors.mocap, p_.rates.physics_hz, p_.rates.mocap_hz),
      rng_(seed),
      wind_(p_.wind, seed),
      wind_on_(p_.wind.any()),
      battery_(p_.battery, p_.vehicle.mass_kg * p_.vehicle.gravity / 4.0),
      battery_on_(p_.battery.enabled),
      inner_div_(p_.rates.inner_loop_hz, p_.rates.physics_hz),
      mocap_div_(p_.rates.mocap_hz, p_.rates.physics_hz),
      dt_(p_.rates.physics_dt()),
      step_(model_.step_coefficients(dt_)),
      constants_(model_.step_constants()) {
  reset(x0, seed);
}

void Simulator::reset(const State& x0, std::uint64_t seed) noexcept {
  x_ = x0;
  QuadrotorModel::normalize(x_);
  rng_.seed(seed);
  wind_.reset(seed);
  battery_.reset();
  rate_.reset();
  mixer_.mix(0.0, Vec3::Zero());
  input_ = PlantInput{};
  input_.motor_thrust_cmd_N = x_.segment<4>(kMotor);  // motors hold their state until commanded
  sp_ = RateSetpoint{};
  att_sp_ = AttitudeSetpoint{};
  mode_ = SetpointMode::kRates;
  tick_ = 0;
  last_inner_tick_ = 0;
  sensors_sampled_ = false;
  inner_due_ = false;
  touchdown_ = Touchdown{};
  resting_ = p_.ground.contact && x_(kPos + 2) <= p_.ground.height_m;
  if (resting_) rest();
  MocapSample s;
  s.x_W = position();
  s.v_W = velocity();
  s.q_WB = attitude();
  mocap_.reset(s);
  gyro_ = omega();
}

void Simulator::set_setpoint(const RateSetpoint& sp) noexcept {
  if (std::isfinite(sp.thrust) && sp.omega_B.allFinite()) {
    sp_ = sp;
    mode_ = SetpointMode::kRates;
  }
}

void Simulator::set_attitude_setpoint(const AttitudeSetpoint& sp) noexcept {
  const Vec4& c = sp.q_WB_d.coeffs();
  if (!std::isfinite(sp.thrust) || !std::isfinite(sp.yaw_rate_ff) || !c.allFinite()) return;
  const Scalar m = c.cwiseAbs().maxCoeff();
  if (!(m > 0.0)) return;
  att_sp_ = sp;
  att_sp_.q_WB_d.coeffs() = c / m;  // scaled first: the norm neither overflows nor vanishes
  att_sp_.q_WB_d.normalize();
  sp_.thrust = sp.thrust;
  mode_ = SetpointMode::kAttitude;
}

SensorEvents Simulator::sample_sensors() noexcept {
  SensorEvents ev;
  if (mocap_div_.fires(tick_)) {
    mocap_.sample(tick_, position(), velocity(), attitude(), rng_);
    ev.mocap_sampled = true;
  }
  ev.mocap_delivered = mocap_.deliver(tick_);
  inner_due_ = inner_div_.fires(tick_);
  if (inner_due_) {
    const Scalar s = p_.sensors.gyro.sigma_radps;
    gyro_ = omega();
    if (s > 0.0) {
      for (int i = 0; i < 3; ++i) gyro_(i) += rng_.normal(s);
    }
    ev.gyro = true;
  }
  sensors_sampled_ = true;
  return ev;
}

void Simulator::advance() noexcept {
  begin_advance();
  model_.step(x_, input_, step_);
  end_advance();
}

void Simulator::advance_together(std::span<Simulator* const> sims) noexcept {
  std::array<PlantLane, kPlantLanes> lanes{};
  Simulator* first = nullptr;  // the first lane's simulator
  std::size_t n = 0;
  for (Simulator* s : sims) {
    s->begin_advance();
    if (!s->constants_.diagonal_inertia) {  // not a lane: alone, as advance() steps it
      s->model_.step(s->x_, s->input_, s->step_);
      continue;
    }
    if (n == 0) first = s;
    lanes[n++] = PlantLane{&s->x_, &s->input_, &s->step_, &s->constants_};
    if (n == lanes.size()) {
      step_plants(lanes);
      n = 0;
    }
  }
  if (n == 1) {  // one left: its own step is the same bits at half the cost of a batch
    first->model_.step(first->x_, first->input_, first->step_);
  } else {
    step_plants(std::span<const PlantLane>(lanes).first(n));
  }
  for (Simulator* s : sims) s->end_advance();
}

void Simulator::begin_advance() noexcept {
  if (!sensors_sampled_) sample_sensors();
  if (inner_due_) {
    // dt of the rate loop: the real time since its last run (exact for irregular divisions).
    // (the nominal period on the first run).
    const Scalar dt_inner = tick_ == 0 ? 1.0 / p_.rates.inner_loop_hz
                                       : static_cast<Scalar>(tick_ - last_inner_tick_) * dt_;
    last_inner_tick_ = tick_;
    if (mode_ == SetpointMode::kAttitude)  // PX4's attitude loop in front of its rate loop
      sp_.omega_B = att_.update(attitude(), att_sp_.q_WB_d, att_sp_.yaw_rate_ff);
    const Vec3& tau = rate_.update(sp_.omega_B, gyro_, dt_inner, &mixer_.output());
    Scalar f_max = p_.vehicle.max_thrust_per_motor_N;
    const MixerOutput* mixed = nullptr;
    if (battery_on_) {  // PX4's scale (1 without compensation), clipped as PX4 clips it
      const Scalar k = battery_.px4_scale();
      mixed = &mixer_.mix(std::min(sp_.thrust * k, 1.0), (tau * k).cwiseMax(-1.0).cwiseMin(1.0));
      f_max *= battery_.thrust_ratio();
    } else {
      mixed = &mixer_.mix(sp_.thrust, tau);
    }
    // Each motor turns its throttle u_i into F_max curve(u_i); the mixer chose u_i as the curve's
    // inverse of t_i, so the command is F_max t_i (exact: 0 <= t_i <= 1). Going through the curve
    // and back would only add an ulp and put a square root and a division on the path from the
    // gyro to the plant.
    input_.motor_thrust_cmd_N = f_max * mixed->rel_thrust;
  }
  if (wind_on_) {
    input_.wind_W = wind_.update(time(), dt_, x_(kPos + 2) - p_.ground.height_m, velocity());
  }
}

void Simulator::end_advance() noexcept {
  ++tick_;
  if (p_.ground.contact) meet_ground();
  if (battery_on_) battery_.step(motor_thrust(), dt_);
  sensors_sampled_ = false;
  inner_due_ = false;
}

void Simulator::meet_ground() noexcept {
  const GroundParams& g = p_.ground;
  if (!(x_(kPos + 2) < g.height_m)) {  // above (a NaN too: the caller sees it)
    resting_ = false;                  // lifted off, or still flying
    return;
  }
  if (resting_) {  // pushed down while resting: the ground holds it
    rest();
    return;
  }
  Touchdown t;
  t.tick = tick_;
  t.time_s = time();
  t.speed_mps = -x_(kVel + 2);
  t.tilt_rad = std::acos(std::clamp(cos_tilt(), -1.0, 1.0));
  t.hard = t.speed_mps > g.max_landing_speed_mps || t.tilt_rad > g.max_landing_tilt_rad;
  touchdown_ = t;
  if (t.hard) return;  // as integrated, for the caller to end the flight
  resting_ = true;
  rest();
}

void Simulator::rest() noexcept {
  x_(kPos + 2) = p_.ground.height_m;
  x_.segment<3>(kVel).setZero();
  x_.segment<3>(kOmega).setZero();
  const Quat level(
      Eigen::AngleAxis<Scalar>(math::euler_from_quaternion(attitude()).z(), Vec3::UnitZ()));
  x_.segment<4>(kQuat) << level.w(), level.x(), level.y(), level.z();
}

Vec3 Simulator::euler() const noexcept { return math::euler_from_quaternion(attitude()); }

Scalar Simulator::cos_tilt() const noexcept {
  const Scalar qx = x_(kQuat + 1), qy = x_(kQuat + 2);
  return 1.0 - 2.0 * (qx * qx + qy * qy);
}

SensorReadout Simulator::measurement() const noexcept {
  const MocapSample& m = mocap_.latest();
  SensorReadout y;
  y.x_W = m.x_W;
  y.v_W = m.v_W;
  y.euler = m.euler;
  y.omega_B = gyro_;
  y.sample_tick = m.tick;
  y.sample_age_s = static_cast<Scalar>(tick_ - m.tick) * dt_;
  return y;
}

}  // namespace supertwist::sim
