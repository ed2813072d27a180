// The simulator as a MAVLink vehicle (`supertwist sitl`): sim::Simulator (plant, PX4-like rate
// loop, mixer, sensors) behind PX4's offboard interface, as far as the bridge uses it:
//   HEARTBEAT (2 Hz and on every change): type quadrotor, autopilot PX4, custom_mode = main mode
//     << 16 | sub mode << 24 (POSCTL 3 at start, OFFBOARD 6, AUTO 4 / LAND 6), base_mode armed bit.
//   COMMAND_LONG -> COMMAND_ACK: DO_SET_MODE (176; param2 = main mode, param3 = sub mode):
//     OFFBOARD only after more than offboard_min_stream_s of setpoints with no gap over
//     offboard_max_gap_s (> 2 Hz), otherwise DENIED; POSCTL and AUTO.LAND accepted. ARM_DISARM
//     (400): arm accepted before touchdown; disarm only on the ground (or with 21196 in param2).
//   SET_ATTITUDE_TARGET addressed to us (OFFBOARD only): type_mask bit 128 set (128) -> rate loop
//     setpoint; bit 128 clear (the attitude used, e.g. 3) -> attitude setpoint with its yaw-rate
//     feed-forward, flown by the simulator's PX4-like attitude controller (vehicle_state.hpp).
//   Offboard loss: in OFFBOARD and armed with no setpoint for com_of_loss_t_s -> AUTO.LAND
//     (COM_OBL_RC_ACT = land).
//   ODOMETRY at the mocap rate (the simulator's mocap samples with their noise and latency; the
//     latest gyro as the rates), frame_id LOCAL_NED, velocity in child_frame_id (BODY_FRD as PX4
//     1.14), reset_counter 0; the stream can be paused (a test hook: `sitl` maps SIGUSR1/SIGUSR2).
//     time_usec is the instant the sample was taken (PX4 stamps ODOMETRY with its estimate's
//     sample time), on the vehicle's boot clock.
//   The boot clock: 0 when the vehicle starts (so seconds to hours off the client's monotonic
//     clock), running at 1 + clock_drift_ppm * 1e-6 times the host's rate.
//   TIMESYNC (mavlink/time_sync.hpp) as PX4 runs it: the client's requests are answered at once
//     with the boot clock; the vehicle sends its own requests at 10 Hz to a locked client and
//     keeps an estimate of the client's clock (the "link" event).
// What it simulates comes as plain parts (SitlVehicleConfig: simulator parameters, initial state,
// seed, motor-fault schedule, the autopilot's controller); `supertwist sitl` takes them from a
// scenario (apps/supertwist/sitl_command.cpp), whose command fault (`fault:`) is the bridge's
// business and is not part of them.
// Until it is armed and in OFFBOARD for the first time the vehicle is held at the initial state (as
// if PX4 hovered it perfectly in Position mode) and physics does not run; from then on physics runs
// in real time x realtime_factor. POSCTL (after the start) and LAND are flown by the autopilot (the
// stc-only controller on the true state, standing in for PX4's position controller): hold the
// position, or descend at land_speed_mps. Below ground_z_m the vehicle has touched down: disarmed,
// physics stops. Motor faults: the configured schedule (times from the physics start) or a uniform
// per-motor loss set in SitlParams, so the bridge meets a fault it did not cause.
// One flight after another: once the vehicle has touched down and disarmed (its client landed it,
// or went silent and AUTO.LAND brought it down) and has stood on the ground for ground_time_s (so
// that the client sees the disarm before anything moves), the flight has ended (event
// "flight_ended"); with serve_next_flight the vehicle is then put back as at start-up (held at the
// initial state, POSCTL, disarmed, physics and sensors reset to t = 0, so the motor-fault
// schedule starts again; event "ready") and the next client is served. ground_time_s is shorter
// than the bridge's setpoint warm-up, so a client that starts at once finds the vehicle reset when
// it checks the distance to trajectory(0).
//
// One client at a time: the vehicle sends nothing until a client has spoken; the first sender of a
// valid HEARTBEAT or SET_ATTITUDE_TARGET with a plausible system id (not 0, not the vehicle's own)
// becomes the client (event "client"): from then on the vehicle sends only to its UDP address and
// hears only it (that address and that sysid; COMMAND_LONG and setpoints from anyone else are
// dropped unanswered). Everything else is counted (SitlLinkStats, the "link" event at exit): a
// second client is ignored while the lock holds. The lock is released (event "client_released")
// when the flight has ended and the vehicle is reset, or when the client has been silent for
// kClientIdleReleaseS while the vehicle is held disarmed at the start, so that the next client can
// connect. The one exception is a ground station the user names (SitlParams::gcs_sysid, `sitl
// --gcs-sysid`; off by default): its COMMAND_LONGs are obeyed from any address, as the pilot's
// (counted, not acknowledged: the vehicle talks to its client only). Every waiting datagram is read
// each step (at most kMaxDatagramsPerStep), empty or junk ones counted and skipped.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/fault/fault_profile.hpp"
#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/link_counters.hpp"
#include "supertwist/mavlink/link_io.hpp"
#include "supertwist/mavlink/time_sync.hpp"
#include "supertwist/mavlink/vehicle_state.hpp"
#include "supertwist/sim/scheduler.hpp"
#include "supertwist/sim/simulator.hpp"

namespace supertwist::sitl {

inline constexpr std::uint8_t kPx4MainModePosctl = 3;
inline constexpr std::uint8_t kPx4MainModeAuto = 4;
inline constexpr std::uint8_t kPx4AutoSubModeLand = 6;
/// Datagrams read per step at most (at 1 kHz: 256 000 datagrams/s).
inline constexpr int kMaxDatagramsPerStep = 256;
/// A client silent this long while the vehicle is held disarmed at the start loses the lock [s].
inline constexpr double kClientIdleReleaseS = 2.0;

/// What the vehicle counted on its link.
struct SitlLinkStats : mavlink::LinkCounters {
  std::uint64_t before_client = 0;      ///< Frames that cannot lock a client, before one is locked.
  std::uint64_t rejected_commands = 0;  ///< COMMAND_LONG not from the client (any of the above).
  std::uint64_t clients = 0;            ///< Times a client was locked.
  std::uint64_t gcs_commands = 0;       ///< COMMAND_LONG from the named ground station, obeyed.
};

struct SitlParams {
  std::uint8_t sysid = 1;
  std::uint8_t compid = 1;
  /// The pilot's ground station: COMMAND_LONG from this sysid is obeyed from any address (0: no
  /// ground station, only the client is obeyed).
  std::uint8_t gcs_sysid = 0;
  /// MAVLink 2 signing (mavlink/signing.hpp): every frame sent is signed, and only frames signed
  /// with the same key are read (the ground station's too). Unset: unsigned, signed ones rejected.
  std::optional<mavlink::SigningConfig> signing;
  Scalar com_of_loss_t_s = 1.0;        ///< PX4 COM_OF_LOSS_T [s], > 0.
  Scalar offboard_min_stream_s = 1.0;  ///< Setpoints needed before OFFBOARD [s].
  Scalar offboard_max_gap_s = 0.5;     ///< A longer gap restarts the count (stream > 2 Hz).
  Scalar heartbeat_period_s = 0.5;
  Scalar realtime_factor = 1.0;  ///< Simulated seconds per wall second, > 0.
  Scalar land_speed_mps = 0.7;
  Scalar ground_z_m = 0.0;
  std::uint8_t odometry_child_frame = mavlink::kMavFrameBodyFrd;
  /// Uniform per-motor effectiveness loss Δk in [0, 1) from uniform_motor_loss_start_s to _end_s
  /// (physics time), given to every motor without a configured fault when > 0.
  Scalar uniform_motor_loss = 0.0;
  Scalar uniform_motor_loss_start_s = 5.0;
  Scalar uniform_motor_loss_end_s = 1e9;
  /// > 0: the whole motor-fault schedule (motor_faults and the uniform loss) repeats with this
  /// period [s, physics time]: effectiveness(t mod period). 0: once (long runs, the soak test).
  Scalar motor_fault_period_s = 0.0;
  /// The boot clock runs this much fast (negative: slow) against the host's [ppm], in
  /// [-1000, 1000].
  Scalar clock_drift_ppm = 0.0;
  /// Answer TIMESYNC and send requests (false: an autopilot without TIMESYNC, for tests).
  bool timesync = true;
  /// Disarmed on the ground this long after a touchdown ends the flight [s], in (0, 1).
  Scalar ground_time_s = 0.5;
  /// After a flight has ended, reset to the start for the next one (false: stay landed).
  bool serve_next_flight = true;
  void validate() const;
};

/// What the vehicle simulates (see the top of this file).
struct SitlVehicleConfig {
  sim::SimulatorParams sim;  ///< Plant, rate loop, mixer, sensors and rates (physics, mocap, ...).
  /// Held here until the first arming in OFFBOARD, and put back here after each flight.
  sim::State initial = sim::State::Zero();
  std::uint64_t seed = 1;           ///< The simulator's generator (sensor noise), at each reset.
  fault::MotorFaults motor_faults;  ///< Per-motor loss, times from the physics start.
  /// The autopilot of POSCTL and AUTO.LAND: the stc-only controller with these parameters, at
  /// sim.rates.controller_hz.
  control::FaultTolerantControllerParams autopilot;
};

struct SitlEvent {
  std::int64_t mono_ns = 0;
  Scalar sim_t = 0.0;  ///< Physics time [s] (0 before the physics start).
  std::string name;
  std::string text;
};

class SitlVehicle {
 public:
  SitlVehicle(const SitlVehicleConfig& config, const SitlParams& params, mavlink::PacketIo& io,
              const mavlink::Clock& clock);

  /// Reads every waiting datagram, then advances physics to the clock's time and sends what is due.
  void step();
  /// Pauses (true) or resumes the ODOMETRY stream (test hook).
  void set_stream_paused(bool paused);

  [[nodiscard]] std::uint8_t main_mode() const noexcept { return main_mode_; }
  [[nodiscard]] std::uint8_t sub_mode() const noexcept { return sub_mode_; }
  [[nodiscard]] bool armed() const noexcept { return armed_; }
  [[nodiscard]] bool flying() const noexcept { return physics_running_; }
  [[nodiscard]] bool touched_down() const noexcept { return touched_down_; }
  /// Flights that have ended (touched down, disarmed, ground_time_s on the ground); see the top of
  /// this file.
  [[nodiscard]] int flights_ended() const noexcept { return flights_ended_; }
  [[nodiscard]] const sim::Simulator& simulator() const noexcept { return sim_; }
  [[nodiscard]] const std::vector<SitlEvent>& events() const noexcept { return events_; }
  [[nodiscard]] std::uint64_t setpoints_received() const noexcept { return setpoints_; }
  [[nodiscard]] std::uint64_t odometry_sent() const noexcept { return odometry_sent_; }
  [[nodiscard]] mavlink::Heartbeat heartbeat() const noexcept;
  [[nodiscard]] SitlLinkStats link_stats() const noexcept;
  [[nodiscard]] bool has_client() const noexcept { return has_client_; }
  [[nodiscard]] const mavlink::UdpAddress& client_address() const noexcept { return client_; }
  /// Position of the vehicle now (held or simulated), ENU [m].
  [[nodiscard]] Vec3 position() const noexcept;
  /// The vehicle's boot clock at host time `mono_ns` [ns] (see the top of this file).
  [[nodiscard]] std::int64_t boot_ns(std::int64_t mono_ns) const noexcept;
  /// The vehicle's side of TIMESYNC: its estimate of the client's clock, and the counters.
  [[nodiscard]] const mavlink::TimeSync& timesync() const noexcept { return timesync_; }
  /// How old the ODOMETRY samples were when the vehicle sent them (its sensor latency and its
  /// loop), quantile q in [0, 1] [s], to kSendAgeBinS; NaN before the first. The link's delay comes
  /// on top (link_impairment.hpp).
  [[nodiscard]] Scalar odometry_send_age_s(Scalar q) const noexcept;
  [[nodiscard]] Scalar odometry_send_age_max_s() const noexcept {
    return static_cast<Scalar>(send_age_max_ns_) * 1e-9;
  }
  static constexpr Scalar kSendAgeBinS = 20e-6;
  static constexpr std::size_t kSendAgeBins = 5000;  ///< Up to 0.1 s; older ones in the last

 private:
  void receive(std::int64_t now);
  /// A frame from `from`: true if it is the client's (locking one if there is none).
  bool accept_frame(const mavlink::Frame& f, const mavlink::UdpAddress& from, std::int64_t now);
  void release_client(std::int64_t now, const char* why);
  void on_frame(const mavlink::Frame& f, std::int64_t now, std::int64_t rx);
  /// Executes a command; acknowledges it to the client when `ack`.
  void on_command(const mavlink::CommandLong& c, std::int64_t now, bool ack = true);
  void set_mode(std::uint8_t main, std::uint8_t sub, std::int64_t now, const std::string& why);
  void physics_tick(std::int64_t now);
  /// The flight has ended: count it and, with serve_next_flight, reset to the start.
  void end_flight(std::int64_t now);
  /// ODOMETRY stamped with the boot clock at host time `sampled_ns`.
  void send_odometry(const mavlink::VehicleState& s, std::int64_t sampled_ns);
  void send_heartbeat(std::int64_t now);
  void event(std::int64_t now, std::string name, std::string text);
  [[nodiscard]] bool stream_ok(std::int64_t now) const noexcept;

  SitlVehicleConfig cfg_;
  SitlParams p_;
  mavlink::PacketIo* io_;
  const mavlink::Clock* clock_;
  sim::State x0_;
  sim::Simulator sim_;
  std::unique_ptr<control::OuterLoopController> autopilot_;  // POSCTL hold and LAND
  fault::MotorFaults motor_faults_;
  bool motor_faults_on_ = false;
  mavlink::Sender sender_;
  mavlink::Parser parser_;
  mavlink::TimeSync timesync_;
  std::array<std::uint8_t, 2048> rx_{};
  SitlLinkStats stats_{};
  bool has_client_ = false;
  mavlink::UdpAddress client_{};
  std::uint8_t client_sysid_ = 0, client_compid_ = 0;
  std::int64_t client_heard_ns_ = 0;

  std::int64_t start_ns_;
  std::uint8_t main_mode_ = kPx4MainModePosctl;
  std::uint8_t sub_mode_ = 0;
  bool armed_ = false;
  bool physics_running_ = false;
  bool touched_down_ = false;
  bool paused_ = false;
  bool flight_ended_ = false;  ///< This touchdown has been counted as the end of a flight.
  int flights_ended_ = 0;
  std::int64_t touchdown_ns_ = 0;
  std::int64_t physics_t0_ns_ = 0;
  std::int64_t last_hb_ns_ = -(std::int64_t{1} << 60);
  std::int64_t next_held_odom_ns_ = 0;
  std::int64_t last_setpoint_ns_ = -(std::int64_t{1} << 60);
  std::int64_t stream_start_ns_ = 0;
  std::uint64_t setpoints_ = 0, odometry_sent_ = 0;
  Vec3 hold_position_ = Vec3::Zero();
  std::int64_t land_start_tick_ = 0;
  Vec3 land_start_ = Vec3::Zero();
  sim::RateDivider ctrl_div_;
  std::vector<SitlEvent> events_;
  std::array<std::uint32_t, kSendAgeBins> send_age_hist_{};
  std::uint64_t send_ages_ = 0;
  std::int64_t send_age_max_ns_ = 0;
};

}  // namespace supertwist::sitl
