// The simulated vehicle: plant (quadrotor_model.hpp, integrated by RK4), PX4-like inner loop
// (rate controller + mixer + thrust curve) and sensors (mocap, gyro), stepped on integer physics
// ticks. It takes what PX4 takes in offboard body-rate mode -- a normalised collective thrust and
// body rates (set_setpoint) -- or in offboard attitude mode -- thrust, a desired attitude and a
// yaw-rate feed-forward (set_attitude_setpoint), flown by PX4's attitude controller
// (attitude_controller.hpp) in front of the rate loop -- so the in-process controller (ClosedLoop)
// and an external one (MAVLink SITL) drive it the same way.
//
// One physics tick n (time t_n = n / physics_hz), split in two so that a controller can run between
// the sensors and the inner loop, as on the vehicle:
//   sample_sensors():  mocap sample of the true state at t_n (if a mocap tick), delivery of every
//                      sample older than the latency; gyro sample (if an inner-loop tick).
//   [caller: read measurement(), set_setpoint(...)]
//   advance():         (attitude setpoint: attitude controller on the plant's attitude -> body-rate
//                      setpoint, if an inner-loop tick) rate controller on the latest gyro
//                      sample -> mixer -> throttles u_i -> motor
//                      thrust commands F_max curve(u_i) = F_max t_i (the mixer's relative
//                      thrusts; if an inner-loop tick; with a battery,
//                      F_max falls with its voltage and PX4's compensation may scale the
//                      setpoints: battery.hpp); the wind for
//                      the step (if any: wind.hpp, at the height above the ground); then one
//                      plant step t_n -> t_n+1 with the inputs held (QuadrotorModel::step: the
//                      motor lag exactly, the rigid body by RK4); quaternion renormalised; the
//                      ground (GroundParams, if contact is on); the battery's state; tick n+1.
// step() does both with the setpoint held. Nothing allocates after construction.
#pragma once

#include <cstdint>
#include <span>

#include "supertwist/math/types.hpp"
#include "supertwist/sim/attitude_controller.hpp"
#include "supertwist/sim/battery.hpp"
#include "supertwist/sim/mixer.hpp"
#include "supertwist/sim/quadrotor_model.hpp"
#include "supertwist/sim/random.hpp"
#include "supertwist/sim/rate_controller.hpp"
#include "supertwist/sim/scheduler.hpp"
#include "supertwist/sim/sensors.hpp"
#include "supertwist/sim/vehicle_params.hpp"
#include "supertwist/sim/wind.hpp"

namespace supertwist::sim {

/// The ground under the vehicle: a plane z = height. With `contact` on (the closed loop's flights;
/// sitl keeps its own touchdown logic and leaves it off) the plant meets it: a vehicle that comes
/// down through it at a vertical speed of at most max_landing_speed and a tilt of at most
/// max_landing_tilt has landed and rests there (z = height, at rest, level, its yaw kept) for as
/// long as its thrust does not lift it; anything faster or more tilted is a hard touchdown, the
/// state left as integrated (just below the ground) for the caller to end the flight. A vehicle
/// that starts at or below the ground rests on it.
struct GroundParams {
  Scalar height_m = 0.0;                           ///< [m], inertial z
  Scalar max_landing_speed_mps = 1.0;              ///< [m/s], > 0
  Scalar max_landing_tilt_rad = 30.0 * kPi / 180;  ///< [rad], in (0, 90] deg
  bool contact = false;                            ///< Set by the closed loop (not a YAML key)
  void validate() const { fields::check_fields(*this); }

  static constexpr const char* kSection = "ground";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"height", "m", Range::closed(-1e4, 1e4)}, p.height_m);
    v(Field{"max_landing_speed", "m/s", Range::closed(0.01, 100.0)}, p.max_landing_speed_mps);
    v(Field{"max_landing_tilt_deg", "deg", Range::closed(0.1, 90.0), fields::kDegree},
      p.max_landing_tilt_rad);
  }
};

/// A touchdown: the step at whose end the vehicle came down through the ground.
struct Touchdown {
  std::int64_t tick = -1;  ///< Physics tick at its end (-1: none yet)
  Scalar time_s = 0.0;     ///< [s]
  Scalar speed_mps = 0.0;  ///< Vertical speed downwards, > 0 [m/s]
  Scalar tilt_rad = 0.0;   ///< Angle of the body z axis from the vertical [rad]
  bool hard = false;       ///< Faster or more tilted than a landing allows
};

struct SimulatorParams {
  VehicleParams vehicle;              ///< The true plant.
  RateControllerParams rate;          ///< PX4-like body-rate loop.
  AttitudeControllerParams attitude;  ///< PX4-like attitude loop (attitude setpoints only).
  SensorParams sensors;               ///< Mocap and gyro.
  Rates rates;                        ///< Physics, inner loop, controller, mocap [Hz].
  WindParams wind;                    ///< Still air by default.
  GroundParams ground;                ///< The plane z = 0, no contact by default.
  BatteryParams battery;              ///< Off by default: an ideal supply.
  void validate() const;              ///< Throws std::invalid_argument naming the bad field.
};

/// What the outer controller sends (PX4 SET_ATTITUDE_TARGET with body rates + thrust).
struct RateSetpoint {
  Scalar thrust = 0.0;          ///< Normalised collective thrust [0, 1].
  Vec3 omega_B = Vec3::Zero();  ///< Body-rate setpoint [rad/s], paper frame (FLU).
};

/// The other form (PX4 SET_ATTITUDE_TARGET with an attitude, a yaw-rate feed-forward and thrust).
struct AttitudeSetpoint {
  Scalar thrust = 0.0;             ///< Normalised collective thrust [0, 1].
  Quat q_WB_d = Quat::Identity();  ///< Desired attitude, body FLU -> world ENU (any non-zero norm).
  Scalar yaw_rate_ff = 0.0;  ///< World-frame yaw-rate feed-forward [rad/s] (PX4 yaw_sp_move_rate).
};

/// Which setpoint the inner loop flies: the last one given.
enum class SetpointMode { kRates, kAttitude };

/// What a controller reads at a tick: the held mocap sample (position, velocity, attitude as
/// Euler angles) with the latest gyro sample as the body rates. The closed loop hands it to the
/// controller as a control::Measurement (experiment/closed_loop.hpp).
struct SensorReadout {
  Vec3 x_W = Vec3::Zero();       ///< Position [m], inertial z up.
  Vec3 v_W = Vec3::Zero();       ///< Velocity [m/s].
  Vec3 euler = Vec3::Zero();     ///< Phi = [phi, theta, psi] [rad].
  Vec3 omega_B = Vec3::Zero();   ///< Body rates [rad/s].
  std::int64_t sample_tick = 0;  ///< Physics tick at which the mocap sample was taken.
  Scalar sample_age_s = 0.0;     ///< Its age now [s]: latency plus the time it has been held.
};

/// Which sensors produced data at the current tick.
struct SensorEvents {
  bool mocap_sampled = false;
  bool mocap_delivered = false;
  bool gyro = false;
};

class Simulator {
 public:
  Simulator(const SimulatorParams& p, const State& x0, std::uint64_t seed);

  /// Back to tick 0 at x0 with a reseeded generator; rate loop and mixer reset, setpoint zero
  /// thrust. The mocap stream starts with a noiseless sample of x0 already delivered and the gyro
  /// reads omega(x0), as if both had been running before t = 0.
  void reset(const State& x0, std::uint64_t seed) noexcept;

  /// Holds a new body-rate setpoint for the inner loop, which flies it from now on (rates mode).
  /// Non-finite values are ignored, as PX4 rejects them.
  void set_setpoint(const RateSetpoint& sp) noexcept;
  /// Holds a new attitude setpoint (attitude mode): at every inner-loop tick the attitude
  /// controller (SimulatorParams::attitude) turns it into the body-rate setpoint of the rate loop.
  /// It works on the plant's true attitude at that tick: PX4's attitude controller uses its
  /// estimator's attitude, which the gyro propagates at the IMU rate and so is close to the truth;
  /// the mocap sample (120 Hz, delayed, noisy) would be a far worse stand-in, and the simulator has
  /// no estimator. A non-finite value or a zero quaternion is ignored (the last setpoint is kept).
  void set_attitude_setpoint(const AttitudeSetpoint& sp) noexcept;
  /// Per-motor effectiveness e_i = 1 - Δk_i in [0, 1] (fault), held until changed.
  void set_motor_effectiveness(const Vec4& e) noexcept { input_.motor_effectiveness = e; }

  SensorEvents sample_sensors() noexcept;  ///< Phase 1 of tick n (see above).
  void advance() noexcept;                 ///< Phase 2 of tick n; ends at tick n + 1.
  /// advance() of each simulator, in order, with their plant steps in lock-step across SIMD lanes
  /// (plant_batch.hpp): every one ends bit for bit where its own advance() would take it. Each
  /// simulator may appear once.
  static void advance_together(std::span<Simulator* const> sims) noexcept;
  SensorEvents step() noexcept {  ///< Both phases with the held setpoint.
    const SensorEvents e = sample_sensors();
    advance();
    return e;
  }

  // --- true state (for the logger and tests only; a controller reads measurement()) ---
  [[nodiscard]] std::int64_t tick() const noexcept { return tick_; }
  [[nodiscard]] Scalar time() const noexcept { return static_cast<Scalar>(tick_) * dt_; }
  [[nodiscard]] Scalar dt() const noexcept { return dt_; }
  [[nodiscard]] const State& state() const noexcept { return x_; }
  [[nodiscard]] Vec3 position() const noexcept { return x_.segment<3>(kPos); }
  [[nodiscard]] Vec3 velocity() const noexcept { return x_.segment<3>(kVel); }
  [[nodiscard]] Quat attitude() const noexcept {
    return Quat(x_(kQuat), x_(kQuat + 1), x_(kQuat + 2), x_(kQuat + 3));
  }
  [[nodiscard]] Vec3 euler() const noexcept;  ///< Phi of (2a) [rad].
  [[nodiscard]] Vec3 omega() const noexcept { return x_.segment<3>(kOmega); }
  [[nodiscard]] Vec4 motor_thrust() const noexcept { return x_.segment<4>(kMotor); }
  /// Thrust the motors deliver now, e_i F_i [N].
  [[nodiscard]] Vec4 delivered_thrust() const noexcept {
    return input_.motor_effectiveness.cwiseProduct(motor_thrust());
  }
  /// cos(tilt) = z-component of the body z axis in the inertial frame.
  [[nodiscard]] Scalar cos_tilt() const noexcept;

  // --- inner loop and sensors ---
  /// The thrust and body-rate setpoint of the rate loop: as given in rates mode; in attitude mode
  /// the attitude controller's output of the last inner-loop tick.
  [[nodiscard]] const RateSetpoint& setpoint() const noexcept { return sp_; }
  [[nodiscard]] SetpointMode setpoint_mode() const noexcept { return mode_; }
  /// The last attitude setpoint (q normalised); meaningful in attitude mode.
  [[nodiscard]] const AttitudeSetpoint& attitude_setpoint() const noexcept { return att_sp_; }
  [[nodiscard]] const AttitudeController& attitude_controller() const noexcept { return att_; }
  [[nodiscard]] const MixerOutput& mixer_output() const noexcept { return mixer_.output(); }
  [[nodiscard]] const RateController& rate_controller() const noexcept { return rate_; }
  [[nodiscard]] const PlantInput& plant_input() const noexcept { return input_; }
  /// Resting on the ground (contact on): landed, or started there, and not lifted off since.
  [[nodiscard]] bool on_ground() const noexcept { return resting_; }
  /// The last touchdown (tick -1: none); its tick tells whether it happened in the last step.
  [[nodiscard]] const Touchdown& last_touchdown() const noexcept { return touchdown_; }
  /// The wind of the last step (zero in still air) and its model.
  [[nodiscard]] const Vec3& wind_velocity() const noexcept { return input_.wind_W; }
  [[nodiscard]] const Wind& wind() const noexcept { return wind_; }
  /// The battery (its state is meaningful only when params().battery.enabled).
  [[nodiscard]] const Battery& battery() const noexcept { return battery_; }
  [[nodiscard]] const MocapSample& mocap() const noexcept { return mocap_.latest(); }
  [[nodiscard]] const Vec3& gyro() const noexcept { return gyro_; }
  /// The held mocap sample with the latest gyro as omega_B: what the controller sees.
  [[nodiscard]] SensorReadout measurement() const noexcept;

  [[nodiscard]] const SimulatorParams& params() const noexcept { return p_; }
  [[nodiscard]] const QuadrotorModel& model() const noexcept { return model_; }
  [[nodiscard]] Random& random() noexcept { return rng_; }

 private:
  SimulatorParams p_;
  QuadrotorModel model_;
  RateController rate_;
  AttitudeController att_;
  Mixer mixer_;
  Mocap mocap_;
  Random rng_;
  Wind wind_;
  bool wind_on_;
  Battery battery_;
  bool battery_on_;
  RateDivider inner_div_;
  RateDivider mocap_div_;
  Scalar dt_;
  QuadrotorModel::StepCoefficients step_;
  QuadrotorModel::StepConstants constants_;
  State x_ = State::Zero();
  PlantInput input_{};
  RateSetpoint sp_{};
  AttitudeSetpoint att_sp_{};
  SetpointMode mode_ = SetpointMode::kRates;
  Vec3 gyro_ = Vec3::Zero();
  std::int64_t tick_ = 0;
  std::int64_t last_inner_tick_ = 0;
  bool sensors_sampled_ = false;
  bool inner_due_ = false;
  bool resting_ = false;
  Touchdown touchdown_{};

  void begin_advance() noexcept;  // advance() up to the plant step: the inner loop, the wind
  void end_advance() noexcept;    // and after it: the tick, the ground, the battery
  void meet_ground() noexcept;    // after an RK4 step, contact on
  void rest() noexcept;           // z = ground, at rest, level with its yaw
};

}  // namespace supertwist::sim
