// The closed loop of docs/design.md's data flow: the paper's controller
// (control::FaultTolerantController, observer (7)-(8) + STC (10)-(14), 200 Hz) flies the simulated
// vehicle (sim::Simulator: plant, PX4-like inner loop, sensors), with the paper's fault injected at
// the command.
//
// Order inside one physics tick n (t_n = n / physics_hz):
//   1. per-motor fault effectiveness e_i(t_n) -> plant (if any motor fault is configured);
//   2. sim.sample_sensors()  (mocap at 120 Hz with latency, gyro at the inner-loop rate);
//   3. at a controller tick: y = held mocap + latest gyro (to_measurement(sim.measurement()));
//      ref = trajectory(t_n);
//      ctrl.update(y, ref, compensation(t_n), 1/controller_hz);
//      f_cmd = f_th - f_loss(t_n)      (fault injection, as in the paper)
//      T = ctrl.normalizer().normalize(f_cmd);
//      setpoint: rates (the default)  sim.set_setpoint({T, omega_d});
//                attitude             sim.set_attitude_setpoint({T, q(Phi_d), psi_d rate});
//      log a row;
//   4. sim.advance()  (rate loop, mixer, motors, RK4 to t_n+1); crash check.
//
// The ground is the plane z = ground.height (0 by default: the paper's frame, z up; its flights
// circle at z = 1.5 m), and the plant meets it (sim::GroundParams). The run ends with a crash, at
// the first physics tick after which
//   * the vehicle came down through the ground faster than ground.max_landing_speed (1 m/s) or
//     tilted more than ground.max_landing_tilt_deg (30 deg) ("hit the ground"),
//   * it is upside down, tilt > 90 deg ("tipped over (tilt > 90 deg)"), or
//   * its state is not finite ("non-finite state");
// or with a landing, at the tick after which it came down through the ground more gently than that
// having flown since it last rested there (climbed kLiftOffClearance above it: a vehicle that
// starts on the ground rests until its thrust lifts it, and a hop lower than that rests again). The
// log then gets one last row at that instant (state after that tick, the command in force), so
// that it shows where the flight ended; FlightLog keeps the time, reason, z and v_z of a crash and
// the speed and tilt of the touchdown.
//
// Alarm and failsafe (control/fault_monitor.hpp), for the controllers with a thrust-loss observer
// (stc-sto, stc-only, inertial-sto), on mission time only: after each controller step the alarm
// sees the estimate (its state is the row's `alarm` column, each detection goes to
// FlightLog::alarm_events, a false alarm when no fault was active), and, until it triggers, the
// thrust-margin monitor sees the estimate and the thrust. When it triggers (FlightLog::
// failsafe_time_s, failsafe_reason) the mission's reference is left for good: x, y held where the
// vehicle was, yaw held, z_d descending from where it was at the monitor's descent_speed() (the
// height above the ground as measured) to control::kDescentTargetBelowGroundM below the ground,
// compensation on. The fault goes on: in the simulator it is the vehicle's, not an artificial one.
// The run then ends as the ground decides: landed (a touchdown gentle enough) or crashed.
//
// Rows: every controller step makes one (record::LogRow). Every log.decimation-th goes to the log
// (kept in log(), or streamed to a record::LogSink: set_log_sink), and every one of them to the
// step sink if there is one (set_step_sink: the metrics, which so never depend on the decimation).
// The observer sees only the measurement and the thrust the controller computed, never f_loss.
//
// Hover calibration (thrust.calibrate_hover = S > 0, control/hover_calibration.hpp): before the
// mission the loop flies S seconds (rounded to whole controller steps) holding trajectory(0)'s
// position and yaw with zero velocity and acceleration, compensation on, no fault injected (the
// uniform and per-motor faults are scheduled on mission time), and no row made (neither the log
// nor the metrics see the calibration). Mission time t = 0 is the first tick after it, so a
// calibrated run's t is the time since the calibration ended and the schedule keeps its meaning.
// At its end the estimate is accepted (the controller's normaliser takes it and its observer is
// reset: OuterLoopController::recalibrate_hover), the vehicle holds trajectory(0) until its
// altitude has settled (control::HoverSettle, at most S more seconds, no row either) and the
// mission flies; or refused (more than
// 30 % from thrust.hover, not settled, no estimate) and the run ends there, nothing of the
// mission flown. A
// crash during the calibration ends the run as any crash (its time is then negative).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>

#include "supertwist/control/baselines/cascaded_pid_controller.hpp"
#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/control/fault_monitor.hpp"
#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/control/hover_calibration.hpp"
#include "supertwist/control/measurement.hpp"
#include "supertwist/control/reference/trajectory.hpp"
#include "supertwist/control/reference/yaw_feed_forward.hpp"
#include "supertwist/control/state_predictor.hpp"
#include "supertwist/fault/command_injection.hpp"
#include "supertwist/fault/fault_profile.hpp"
#include "supertwist/math/field_table.hpp"
#include "supertwist/record/flight_log.hpp"
#include "supertwist/record/log_row.hpp"
#include "supertwist/sim/scheduler.hpp"
#include "supertwist/sim/simulator.hpp"

namespace supertwist::experiment {

/// Initial plant state. NaN means "default": position = trajectory(0), motors at hover thrust.
struct InitialState {
  Vec3 position = Vec3::Constant(std::numeric_limits<Scalar>::quiet_NaN());  ///< [m]
  Vec3 velocity = Vec3::Zero();                                              ///< [m/s]
  Vec3 euler = Vec3::Zero();                                                 ///< Phi [rad]
  Vec3 omega_B = Vec3::Zero();                                               ///< [rad/s]
  Scalar motor_thrust_N =
      std::numeric_limits<Scalar>::quiet_NaN();  ///< Each motor [N]; NaN: M g / 4.

  static constexpr const char* kSection = "initial";
  template <class Self, class V>
  static void visit_fields(Self& x, V&& v) {
    using fields::Field, fields::Range, fields::kDegree;
    v(Field{"position", "m", Range::closed(-1e5, 1e5), 1.0, true}, x.position);
    v(Field{"velocity", "m/s", Range::closed(-1e3, 1e3)}, x.velocity);
    v(Field{"euler_deg", "deg", Range::closed(-180.0, 180.0), kDegree}, x.euler);
    v(Field{"omega", "rad/s", Range::closed(-100.0, 100.0)}, x.omega_B);
    v(Field{"motor_thrust", "N", Range::non_negative(1e4), 1.0, true}, x.motor_thrust_N);
  }
  void validate() const { fields::check_fields(*this); }  ///< The table (NaN: not given).
};

/// What the simulator's sensors read (sim::SensorReadout) as the controller's measurement.
[[nodiscard]] inline control::Measurement to_measurement(const sim::SensorReadout& s) noexcept {
  control::Measurement y;
  y.x_W = s.x_W;
  y.v_W = s.v_W;
  y.euler = s.euler;
  y.omega_B = s.omega_B;
  y.age_s = s.sample_age_s;
  return y;
}

/// One log row (record/log_row.hpp), as the bridge writes it too.
using record::make_log_row;

/// What the closed loop sends to the simulated vehicle (scenario key `setpoint`).
enum class SetpointInterface {
  /// Thrust and the body rates omega_d of (14), flown by the rate loop (PX4 SET_ATTITUDE_TARGET
  /// with type_mask 128). The default.
  kRates,
  /// Thrust and the attitude Phi_d of (13c, d) as a quaternion, with the reference's yaw rate as
  /// feed-forward, flown by PX4's attitude controller in front of the rate loop
  /// (sim::AttitudeController; PX4 SET_ATTITUDE_TARGET with the attitude, type_mask 3). omega_d is
  /// not sent: its roll and pitch parts would be ignored by PX4, and its yaw part is feedback
  /// (-lambda_omega R_q (Phi - Phi_d)), not a feed-forward.
  kAttitude,
};
[[nodiscard]] const char* setpoint_interface_name(SetpointInterface s) noexcept;

struct ClosedLoopConfig {
  sim::SimulatorParams sim;                           ///< Plant, rate loop, sensors, rates.
  control::FaultTolerantControllerParams controller;  ///< Model, observer, STC gains, normaliser.
  /// Which outer controller flies: the paper's stc-sto by default, or a baseline.
  control::ControllerKind controller_kind = control::ControllerKind::kStcSto;
  /// Body rates (the paper's interface as we read it, the default) or attitude setpoints.
  SetpointInterface setpoint = SetpointInterface::kRates;
  /// Carry each measurement forward over its age (the sensor latency and the time it is held) with
  /// the controller's model, the commands sent and the observer's estimate, before the controller
  /// step (control/state_predictor.hpp, as `fly` does over its link); the observer steps on the
  /// measurement with the thrust that acted at its instant. Off by default (the paper's loop).
  bool predict = false;
  control::CascadedPidParams pid;          ///< Gains of the cascaded-pid baseline.
  fault::ThrustFault fault;                ///< Uniform command fault (paper). Default none.
  fault::CompensationWindow compensation;  ///< Paper: on from 0 s until 30 s.
  fault::MotorFaults motor_faults;         ///< Per-motor loss (beyond the paper). Default none.
  InitialState initial;
  control::AlarmParams alarm;        ///< The fault alarm (controllers with a thrust-loss observer).
  control::FailsafeParams failsafe;  ///< The thrust-margin failsafe (likewise). On by default.
  Scalar duration_s = 60.0;          ///< [s], > 0.
  std::uint64_t seed = 1;            ///< Seed of the run's one generator.
  int log_decimation = 1;            ///< Log every n-th controller step, >= 1.
  /// Every part's validate(), the top-level and log tables below, and initial.motor_thrust within
  /// the motors' range. Throws std::invalid_argument (a fields::FieldError naming the key).
  void validate() const;

  /// The top-level numbers (the parts have their own tables and sections).
  static constexpr const char* kSection = "";
  template <class Self, class V>
  static void visit_fields(Self& c, V&& v) {
    v(fields::Field{"duration", "s", fields::Range::closed(1e-6, 1e6)}, c.duration_s);
  }
  /// The "log" section.
  static constexpr const char* kLogSection = "log";
  template <class Self, class V>
  static void visit_log_fields(Self& c, V&& v) {
    v(fields::Field{"decimation", "", fields::Range::closed(1, 1000000)}, c.log_decimation);
  }
};

class ClosedLoop {
 public:
  /// The trajectory must outlive the ClosedLoop. Throws std::invalid_argument on a bad config.
  ClosedLoop(const ClosedLoopConfig& cfg, const control::Trajectory& trajectory);

  /// Back to t = 0: plant at the initial state, controller reset, generator reseeded, log cleared
  /// and reserved for the whole run (up to kMaxReservedRows; a longer in-memory log grows as it
  /// flies, so stream long flights to a sink instead).
  void reset();
  /// Logged rows go to `sink` as they are flown instead of into log() (which then keeps only the
  /// crash fields): a flight of any length in constant memory. nullptr: back to the in-memory log.
  /// The sink must outlive the runs; takes effect at the next reset().
  void set_log_sink(record::LogSink* sink) noexcept { log_sink_ = sink; }
  /// Every controller step's row (whatever the log decimation), and the crash row, also goes to
  /// `sink`: what the metrics are computed from (experiment/summary.hpp's SummaryBuilder).
  void set_step_sink(record::LogSink* sink) noexcept { step_sink_ = sink; }
  /// The largest in-memory log reset() reserves [rows] (264 MB).
  static constexpr std::size_t kMaxReservedRows = std::size_t{1} << 20;
  /// How far above the ground a vehicle must have climbed for its next touchdown to end the run
  /// [m].
  static constexpr Scalar kLiftOffClearance = 0.1;
  /// One physics tick (see the order above). Returns false once the run is over (duration reached
  /// or crashed) and then does nothing. Allocation-free.
  bool step() noexcept;
  /// step() of each unfinished loop, with their plants stepped in lock-step across SIMD lanes
  /// (sim::Simulator::advance_together): each ends bit for bit where its own step() would take
  /// it. Returns how many are still running. Each loop may appear once. Allocation-free.
  static std::size_t step_together(std::span<ClosedLoop* const> loops) noexcept;
  /// reset(), then step() until the end; returns the log (moved out).
  record::FlightLog run();
  /// The log so far, moved out (the loop keeps an empty one).
  record::FlightLog take_log() noexcept;

  [[nodiscard]] const record::FlightLog& log() const noexcept { return log_; }
  [[nodiscard]] const sim::Simulator& simulator() const noexcept { return sim_; }
  [[nodiscard]] const control::OuterLoopController& controller() const noexcept { return *ctrl_; }
  [[nodiscard]] const ClosedLoopConfig& config() const noexcept { return cfg_; }
  [[nodiscard]] bool finished() const noexcept { return finished_; }
  [[nodiscard]] std::int64_t total_ticks() const noexcept { return total_ticks_; }
  /// The plant state the run starts from (InitialState resolved).
  [[nodiscard]] const sim::State& initial_state() const noexcept { return x0_; }
  /// True loss [N] applied at the last controller step (uniform fault + per-motor deficit).
  [[nodiscard]] Scalar last_f_loss() const noexcept { return last_f_loss_; }
  /// Time of the last row produced (a controller step or the crash row) [s]; 0 before the first.
  [[nodiscard]] Scalar last_row_time() const noexcept { return last_row_t_; }
  /// Rows logged so far (in log() or handed to the log sink).
  [[nodiscard]] std::size_t logged_rows() const noexcept { return logged_rows_; }
  /// The fault alarm and the thrust-margin monitor (empty for a controller without an observer).
  [[nodiscard]] const std::optional<control::FaultAlarm>& alarm() const noexcept { return alarm_; }
  [[nodiscard]] const std::optional<control::ThrustMarginMonitor>& thrust_margin() const noexcept {
    return margin_;
  }
  /// The hover calibration's result once it is over (accepted, refused, or cut short by a crash);
  /// empty while it runs and when thrust.calibrate_hover is 0.
  [[nodiscard]] const std::optional<control::HoverCalibrationResult>& calibration() const noexcept {
    return calibration_;
  }
  /// The calibration hover's length as flown (whole controller steps) [s]; 0 when off.
  [[nodiscard]] Scalar calibration_seconds() const noexcept {
    return static_cast<Scalar>(calib_ticks_) / cfg_.sim.rates.physics_hz;
  }

 private:
  /// The row of the state now; to the step sink if `step`, to the log if `logged`.
  /// The mission's reference at t, or the failsafe descent's once it triggered.
  [[nodiscard]] control::TrajectoryPoint reference(Scalar t,
                                                   const control::Measurement& y) noexcept;
  /// After a mission step: the alarm and the thrust-margin monitor see it.
  void monitor(Scalar t, bool fault_active) noexcept;
  void emit_row(Scalar t, const control::TrajectoryPoint& ref, Scalar throttle, Scalar f_loss,
                bool fault_active, bool comp_active, bool step, bool logged) noexcept;
  /// step() up to the physics step (false: finished, nothing done) and from it.
  bool begin_step() noexcept;
  bool end_step() noexcept;
  /// After a physics step: a crash or a landing ends the run (see the top). True when it ends.
  bool check_end() noexcept;
  /// Tick n in simulated nanoseconds (the prediction's time base).
  [[nodiscard]] std::int64_t sim_ns(std::int64_t n) const noexcept {
    return std::llround(static_cast<double>(n) * 1e9 / cfg_.sim.rates.physics_hz);
  }
  /// Mission time of physics tick n [s] (negative during the calibration).
  [[nodiscard]] Scalar mission_time(std::int64_t n) const noexcept {
    return static_cast<Scalar>(n - mission_start_tick_) * sim_.dt();
  }
  /// The sensors' readout as the controller's measurement (fresh when its sample is new since the
  /// last call).
  control::Measurement measure() noexcept;
  /// One controller step at physics tick n of the calibration hover or of the settling after it
  /// (no fault, no row).
  void calibration_step(std::int64_t n) noexcept;
  /// The command to the simulator in the configured interface: thrust T and the command's
  /// omega_d (rates), or T, q(Phi_d) and the yaw rate of psi_d over the step (attitude). Returns
  /// that yaw rate (0 for rates).
  Scalar send(Scalar throttle, const control::Command& cmd, Scalar yaw_d) noexcept;
  /// The end of the calibration: accept (recalibrate the controller) or refuse (end the run).
  void finish_calibration() noexcept;

  ClosedLoopConfig cfg_;
  const control::Trajectory* traj_;
  sim::State x0_;
  sim::Simulator sim_;
  std::unique_ptr<control::OuterLoopController> ctrl_;
  sim::RateDivider ctrl_div_;
  Scalar ctrl_dt_;
  std::int64_t calib_ticks_;             ///< Physics ticks of the calibration hover (0: off)
  std::int64_t mission_ticks_;           ///< Physics ticks of the mission
  std::int64_t mission_start_tick_ = 0;  ///< Its first tick (after calibration and settling)
  std::int64_t total_ticks_ = 0;         ///< Calibration + settling + mission
  control::HoverSettle settle_;
  control::TrajectoryPoint hover_ref_;  ///< trajectory(0) at rest: the calibration's reference
  std::optional<control::HoverCalibrator> calibrator_;
  std::optional<control::HoverCalibrationResult> calibration_;
  std::optional<control::FaultAlarm> alarm_;
  std::optional<control::ThrustMarginMonitor> margin_;
  bool descending_ = false;           ///< The failsafe triggered: the descent flies
  control::TrajectoryPoint descent_;  ///< Its reference (z_d moves each step)
  std::int64_t ctrl_steps_ = 0;
  bool motor_faults_ = false;
  bool finished_ = false;
  bool step_calibrating_ = false;  // the tick being stepped is one of the calibration
  bool climbed_ = false;  ///< Flown kLiftOffClearance above the ground since it last rested
  Scalar last_f_loss_ = 0.0;
  Scalar last_throttle_ = 0.0;
  control::YawFeedForward yaw_ff_;  ///< The attitude setpoint's yaw-rate feed-forward
  /// With predict: what was sent, times in sim ns (on the heap, and only then: 48 kB that would
  /// otherwise sit between the loop's hot members).
  std::unique_ptr<control::CommandHistory> history_;
  std::int64_t last_sample_tick_ = -1;  // of the mocap sample handed over last (for fresh)
  record::FlightLog log_;
  record::LogSink* log_sink_ = nullptr;
  record::LogSink* step_sink_ = nullptr;
  Scalar last_row_t_ = 0.0;
  Scalar last_logged_t_ = -std::numeric_limits<Scalar>::infinity();
  std::size_t logged_rows_ = 0;
};

}  // namespace supertwist::experiment
