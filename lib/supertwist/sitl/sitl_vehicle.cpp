#include "supertwist/sitl/sitl_vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "supertwist/control/baselines/cascaded_pid_controller.hpp"
#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/control/measurement.hpp"
#include "supertwist/math/rotation.hpp"

namespace supertwist::sitl {

using namespace mavlink;  // the MAVLink vocabulary: messages, constants, codec, PacketIo, Clock

namespace {
Scalar seconds(std::int64_t ns) { return static_cast<Scalar>(ns) * 1e-9; }
std::string fmt(const char* f, Scalar a, Scalar b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}
const SitlParams& validated(const SitlParams& p) {
  p.validate();
  return p;
}
/// The autopilot reads the simulator's sensors as a controller's measurement.
control::Measurement measurement_of(const sim::SensorReadout& s) noexcept {
  control::Measurement y;
  y.x_W = s.x_W;
  y.v_W = s.v_W;
  y.euler = s.euler;
  y.omega_B = s.omega_B;
  return y;
}
}  // namespace

void SitlParams::validate() const {
  auto req = [](bool ok, const char* what, Scalar v, const char* range) {
    if (!ok)
      throw std::invalid_argument(std::string(what) + " = " + std::to_string(v) + " out of range " +
                                  range);
  };
  req(com_of_loss_t_s > 0 && com_of_loss_t_s < 60, "com_of_loss_t", com_of_loss_t_s, "(0, 60) s");
  req(offboard_min_stream_s >= 0, "offboard_min_stream", offboard_min_stream_s, ">= 0 s");
  req(offboard_max_gap_s > 0, "offboard_max_gap", offboard_max_gap_s, "> 0 s");
  req(heartbeat_period_s > 0 && heartbeat_period_s <= 1, "heartbeat_period", heartbeat_period_s,
      "(0, 1] s");
  req(realtime_factor > 0 && realtime_factor <= 100, "realtime_factor", realtime_factor,
      "(0, 100]");
  req(land_speed_mps > 0 && land_speed_mps <= 3, "land_speed", land_speed_mps, "(0, 3] m/s");
  req(uniform_motor_loss >= 0 && uniform_motor_loss < 1, "motor_loss", uniform_motor_loss,
      "[0, 1)");
  req(uniform_motor_loss_end_s >= uniform_motor_loss_start_s, "motor_loss_end",
      uniform_motor_loss_end_s, ">= motor_loss_start");
  req(motor_fault_period_s >= 0 && motor_fault_period_s <= 1e6, "motor_fault_period",
      motor_fault_period_s, "[0, 1e6] s");
  req(ground_time_s > 0 && ground_time_s < 1, "ground_time", ground_time_s, "(0, 1) s");
  req(clock_drift_ppm >= -1000 && clock_drift_ppm <= 1000, "clock_drift", clock_drift_ppm,
      "[-1000, 1000] ppm");
}

SitlVehicle::SitlVehicle(const SitlVehicleConfig& config, const SitlParams& params, PacketIo& io,
                         const Clock& clock)
    : cfg_(config),
      p_(validated(params)),
      io_(&io),
      clock_(&clock),
      x0_(cfg_.initial),
      sim_(cfg_.sim, x0_, cfg_.seed),
      autopilot_(control::make_outer_loop_controller(control::ControllerKind::kStcOnly,
                                                     cfg_.autopilot, control::CascadedPidParams{})),
      motor_faults_(cfg_.motor_faults),
      sender_(p_.sysid, p_.compid),
      timesync_({}, p_.sysid),
      start_ns_(clock.now_ns()),
      ctrl_div_(cfg_.sim.rates.controller_hz, cfg_.sim.rates.physics_hz) {
  if (p_.uniform_motor_loss > 0) {
    for (fault::Profile& d : motor_faults_.dk) {
      if (d.magnitude == 0.0) {
        d = fault::Profile::abrupt(p_.uniform_motor_loss, p_.uniform_motor_loss_start_s,
                                   p_.uniform_motor_loss_end_s);
      }
    }
  }
  if (p_.signing) {
    sender_.enable_signing(*p_.signing);
    parser_.enable_signing(*p_.signing);
  }
  motor_faults_on_ = motor_faults_.any();
  next_held_odom_ns_ = start_ns_;
  events_.reserve(64);
  io_->clear_peer();  // nothing is sent before a client has spoken
}

SitlLinkStats SitlVehicle::link_stats() const noexcept {
  SitlLinkStats s = stats_;
  const mavlink::ParserStats& ps = parser_.stats();
  s.malformed = ps.malformed();
  s.unsigned_frames = ps.unsigned_frames;
  s.bad_signature = ps.bad_signature;
  s.replayed = ps.replayed;
  s.garbage_bytes = parser_.stats().discarded_bytes;
  return s;
}

bool SitlVehicle::accept_frame(const Frame& f, const UdpAddress& from, std::int64_t now) {
  const bool command = f.msgid == CommandLong::kSpec.id;
  if (has_client_) {
    if (f.sysid != client_sysid_ || f.compid != client_compid_) {
      ++stats_.foreign_system;
      if (command) ++stats_.rejected_commands;
      return false;
    }
    client_heard_ns_ = now;
    ++stats_.frames;
    return true;
  }
  const bool can_lock = f.msgid == Heartbeat::kSpec.id || f.msgid == SetAttitudeTarget::kSpec.id;
  if (!can_lock || f.sysid == 0 || f.sysid == p_.sysid) {
    ++stats_.before_client;
    if (command) ++stats_.rejected_commands;
    return false;
  }
  has_client_ = true;
  client_ = from;
  client_sysid_ = f.sysid;
  client_compid_ = f.compid;
  client_heard_ns_ = now;
  ++stats_.clients;
  ++stats_.frames;
  timesync_.reset();       // a new client, a new clock
  send_age_hist_.fill(0);  // and its flight's figures
  send_ages_ = 0;
  send_age_max_ns_ = 0;
  io_->set_peer(from);
  event(now, "client",
        "client " + std::to_string(f.sysid) + "/" + std::to_string(f.compid) + " at " +
            from.to_string() + ": locked until its flight has ended (others are ignored)");
  return true;
}

void SitlVehicle::release_client(std::int64_t now, const char* why) {
  if (!has_client_) return;
  has_client_ = false;
  io_->clear_peer();
  event(now, "client_released", "client at " + client_.to_string() + " released (" + why + ")");
}

void SitlVehicle::receive(std::int64_t now) {
  int read = 0;
  for (; read < kMaxDatagramsPerStep; ++read) {
    const UdpReceive r = io_->poll(rx_);
    if (!r.received) break;  // nothing more waiting (an empty datagram is received, size 0)
    if (!mavlink::admit_datagram(r, stats_)) continue;
    const bool from_client = !has_client_ || r.from == client_;
    if (!from_client && p_.gcs_sysid == 0) {
      ++stats_.foreign_address;
      continue;
    }
    parser_.reset();
    bool foreign = false;
    const std::size_t frames =
        parser_.feed(std::span<const std::uint8_t>(rx_.data(), r.size), [&](const Frame& f) {
          const bool command = f.msgid == CommandLong::kSpec.id;
          if (command && p_.gcs_sysid != 0 && f.sysid == p_.gcs_sysid) {
            ++stats_.gcs_commands;
            CommandLong c;
            decode(f, c);
            on_command(c, now, false);
          } else if (!from_client) {
            foreign = true;
            if (command) ++stats_.rejected_commands;
          } else if (accept_frame(f, r.from, now)) {
            on_frame(f, now, r.rx_ns >= 0 ? r.rx_ns : now);
          }
        });
    if (foreign) ++stats_.foreign_address;
    if (frames == 0) ++stats_.no_frame;
  }
  if (read == kMaxDatagramsPerStep) ++stats_.drain_limited;
}

Heartbeat SitlVehicle::heartbeat() const noexcept {
  Heartbeat hb;
  hb.type = kMavTypeQuadrotor;
  hb.autopilot = kMavAutopilotPx4;
  hb.base_mode = static_cast<std::uint8_t>(kMavModeFlagCustomModeEnabled |
                                           (armed_ ? kMavModeFlagSafetyArmed : 0));
  hb.custom_mode = (static_cast<std::uint32_t>(main_mode_) << 16) |
                   (static_cast<std::uint32_t>(sub_mode_) << 24);
  hb.system_status = armed_ ? kMavStateActive : kMavStateStandby;
  hb.mavlink_version = 3;
  return hb;
}

Vec3 SitlVehicle::position() const noexcept {
  return physics_running_ || touched_down_ ? sim_.position() : x0_.segment<3>(sim::kPos);
}

void SitlVehicle::event(std::int64_t now, std::string name, std::string text) {
  const Scalar t = physics_running_ || touched_down_ ? sim_.time() : 0.0;
  events_.push_back({now, t, std::move(name), std::move(text)});
}

void SitlVehicle::send_heartbeat(std::int64_t now) {
  io_->send(sender_.pack(heartbeat()));
  last_hb_ns_ = now;
}

void SitlVehicle::set_stream_paused(bool paused) {
  if (paused == paused_) return;
  paused_ = paused;
  event(clock_->now_ns(), paused ? "odometry_paused" : "odometry_resumed",
        paused ? "ODOMETRY stream paused" : "ODOMETRY stream resumed");
}

bool SitlVehicle::stream_ok(std::int64_t now) const noexcept {
  return seconds(now - last_setpoint_ns_) <= p_.offboard_max_gap_s &&
         seconds(now - stream_start_ns_) > p_.offboard_min_stream_s;
}

void SitlVehicle::set_mode(std::uint8_t main, std::uint8_t sub, std::int64_t now,
                           const std::string& why) {
  if (main == main_mode_ && sub == sub_mode_) return;
  main_mode_ = main;
  sub_mode_ = sub;
  const char* name = main == kPx4MainModeOffboard                             ? "OFFBOARD"
                     : main == kPx4MainModeAuto && sub == kPx4AutoSubModeLand ? "AUTO.LAND"
                     : main == kPx4MainModePosctl                             ? "POSCTL"
                                                                              : "OTHER";
  event(now, main == kPx4MainModeAuto && sub == kPx4AutoSubModeLand ? "mode_land" : "mode",
        std::string(name) + " (" + why + ")");
  if (physics_running_) {
    hold_position_ = sim_.position();
    land_start_ = sim_.position();
    land_start_tick_ = sim_.tick();
    autopilot_->reset();
  }
  send_heartbeat(now);  // PX4 announces a mode change at once
}

void SitlVehicle::on_command(const CommandLong& c, std::int64_t now, bool acknowledge) {
  CommandAck ack;
  ack.command = c.command;
  ack.result = kMavResultUnsupported;
  ack.target_system = 0;
  if (c.target_system != p_.sysid && c.target_system != 0) return;
  if (c.command == kMavCmdDoSetMode) {
    const auto main = static_cast<std::uint8_t>(std::lround(c.param2));
    const auto sub = static_cast<std::uint8_t>(std::lround(c.param3));
    if ((std::lround(c.param1) & 1) == 0) {
      ack.result = kMavResultDenied;
    } else if (main == kPx4MainModeOffboard) {
      if (stream_ok(now)) {
        ack.result = kMavResultAccepted;
        set_mode(main, 0, now, "commanded");
      } else {
        ack.result = kMavResultDenied;
        event(now, "offboard_rejected",
              fmt("OFFBOARD refused: %.2f s of setpoints (need > %.2f s)",
                  seconds(now - stream_start_ns_), p_.offboard_min_stream_s));
      }
    } else if (main == kPx4MainModePosctl ||
               (main == kPx4MainModeAuto && sub == kPx4AutoSubModeLand)) {
      ack.result = kMavResultAccepted;
      set_mode(main, main == kPx4MainModeAuto ? sub : 0, now, "commanded");
    } else {
      ack.result = kMavResultUnsupported;
    }
  } else if (c.command == kMavCmdComponentArmDisarm) {
    if (c.param1 > 0.5F) {
      if (touched_down_) {
        ack.result = kMavResultDenied;
      } else {
        ack.result = kMavResultAccepted;
        if (!armed_) {
          armed_ = true;
          event(now, "armed", "armed");
          send_heartbeat(now);
        }
      }
    } else {
      const bool on_ground = !physics_running_ || touched_down_;
      if (on_ground || std::lround(c.param2) == 21196) {
        ack.result = kMavResultAccepted;
        if (armed_) {
          armed_ = false;
          event(now, "disarmed", "disarmed (commanded)");
          send_heartbeat(now);
        }
      } else {
        ack.result = kMavResultDenied;
      }
    }
  }
  if (acknowledge) io_->send(sender_.pack(ack));
}

std::int64_t SitlVehicle::boot_ns(std::int64_t mono_ns) const noexcept {
  const std::int64_t up = mono_ns - start_ns_;
  if (p_.clock_drift_ppm == 0.0) return up;
  return up + std::llround(static_cast<double>(up) * p_.clock_drift_ppm * 1e-6);
}

void SitlVehicle::on_frame(const Frame& f, std::int64_t now, std::int64_t rx) {
  if (f.msgid == Timesync::kSpec.id) {
    if (!p_.timesync) return;
    Timesync m;
    decode(f, m);
    if (const auto answer = timesync_.handle(m, f.sysid, f.compid, boot_ns(rx), boot_ns(now))) {
      io_->send(sender_.pack(*answer));
    }
  } else if (f.msgid == CommandLong::kSpec.id) {
    CommandLong c;
    decode(f, c);
    on_command(c, now);
  } else if (f.msgid == SetAttitudeTarget::kSpec.id) {
    SetAttitudeTarget m;
    decode(f, m);
    if (m.target_system != p_.sysid) return;
    // Either of PX4's modes: body rates + thrust (bit 128 set) or attitude + yaw-rate
    // feed-forward + thrust (bit 128 clear), read as PX4 reads them (vehicle_state.hpp).
    const AttitudeTargetCommand c = command_from_setpoint(m);
    const bool attitude = c.mode == AttitudeTargetMode::kAttitude;
    const RatesThrust& rt = c.rates;
    const AttitudeThrust& at = c.attitude;
    if (attitude) {  // PX4 rejects non-finite values; a zero quaternion has no attitude
      if (!std::isfinite(at.thrust) || !std::isfinite(at.yaw_rate) ||
          !at.q_WB_d.coeffs().allFinite() || !(at.q_WB_d.coeffs().cwiseAbs().maxCoeff() > 0.0))
        return;
    } else if (!std::isfinite(rt.thrust) || !rt.omega_B.allFinite()) {
      return;  // PX4 rejects these
    }
    if (seconds(now - last_setpoint_ns_) > p_.offboard_max_gap_s) stream_start_ns_ = now;
    last_setpoint_ns_ = now;
    ++setpoints_;
    if (main_mode_ == kPx4MainModeOffboard && physics_running_) {
      if (attitude) {
        sim_.set_attitude_setpoint({std::clamp(at.thrust, 0.0, 1.0), at.q_WB_d, at.yaw_rate});
      } else {
        sim_.set_setpoint({std::clamp(rt.thrust, 0.0, 1.0), rt.omega_B});
      }
    }
  }
}

Scalar SitlVehicle::odometry_send_age_s(Scalar q) const noexcept {
  if (send_ages_ == 0) return std::numeric_limits<Scalar>::quiet_NaN();
  const auto rank = static_cast<std::uint64_t>(
      std::max<Scalar>(1.0, std::ceil(q * static_cast<Scalar>(send_ages_))));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kSendAgeBins; ++i) {
    seen += send_age_hist_[i];
    if (seen >= rank) return (static_cast<Scalar>(i) + 0.5) * kSendAgeBinS;
  }
  return odometry_send_age_max_s();
}

void SitlVehicle::send_odometry(const VehicleState& s, std::int64_t sampled_ns) {
  const std::int64_t age = clock_->now_ns() - sampled_ns;
  if (age >= 0) {
    const auto bin = std::min<std::size_t>(
        kSendAgeBins - 1, static_cast<std::size_t>(static_cast<Scalar>(age) * 1e-9 / kSendAgeBinS));
    ++send_age_hist_[bin];
    ++send_ages_;
    send_age_max_ns_ = std::max(send_age_max_ns_, age);
  }
  const auto t_us =
      static_cast<std::uint64_t>(std::max<std::int64_t>(0, boot_ns(sampled_ns)) / 1000);
  io_->send(sender_.pack(odometry_from_state(s, t_us, 0, p_.odometry_child_frame)));
  ++odometry_sent_;
}

void SitlVehicle::physics_tick(std::int64_t now) {
  const Scalar t = sim_.time();
  if (motor_faults_on_) {
    const Scalar tf = p_.motor_fault_period_s > 0 ? std::fmod(t, p_.motor_fault_period_s) : t;
    sim_.set_motor_effectiveness(motor_faults_.effectiveness(tf));
  }
  const sim::SensorEvents ev = sim_.sample_sensors();
  if (ev.mocap_delivered && !paused_) {
    const sim::MocapSample& m = sim_.mocap();
    VehicleState s;
    s.x_W = m.x_W;
    s.v_W = m.v_W;
    s.q_WB = m.q_WB;
    s.omega_B = sim_.gyro();
    // The host time of the sample's instant: physics runs from physics_t0_ns_ at realtime_factor.
    const double sampled_s = static_cast<double>(m.tick) * sim_.dt() / p_.realtime_factor;
    send_odometry(s, physics_t0_ns_ + static_cast<std::int64_t>(std::llround(sampled_s * 1e9)));
  }
  const bool land = main_mode_ == kPx4MainModeAuto && sub_mode_ == kPx4AutoSubModeLand;
  if (!armed_) {
    sim_.set_setpoint({0.0, Vec3::Zero()});
  } else if (main_mode_ != kPx4MainModeOffboard && ctrl_div_.fires(sim_.tick())) {
    control::TrajectoryPoint ref;
    ref.position = hold_position_;
    if (land) {
      const Scalar tl = static_cast<Scalar>(sim_.tick() - land_start_tick_) * sim_.dt();
      const Scalar z_d = std::max(land_start_.z() - p_.land_speed_mps * tl, p_.ground_z_m - 0.5);
      ref.position = Vec3(land_start_.x(), land_start_.y(), z_d);
      ref.velocity = Vec3(0, 0, -p_.land_speed_mps);
    }
    autopilot_->update(measurement_of(sim_.measurement()), ref, false,
                       1.0 / cfg_.sim.rates.controller_hz);
    sim_.set_setpoint({autopilot_->command().thrust_norm, autopilot_->command().omega_d_B});
  }
  sim_.advance();
  if (sim_.position().z() <= p_.ground_z_m) {
    touched_down_ = true;
    touchdown_ns_ = now;
    physics_running_ = false;
    event(now, "touchdown",
          fmt("touched down at t = %.3f s, vz = %.2f m/s", sim_.time(), sim_.velocity().z()));
    if (armed_) {
      armed_ = false;
      event(now, "disarmed", "disarmed (landed)");
    }
    send_heartbeat(now);
  }
}

void SitlVehicle::end_flight(std::int64_t now) {
  flight_ended_ = true;
  ++flights_ended_;
  event(now, "flight_ended",
        "flight " + std::to_string(flights_ended_) +
            fmt(" ended: landed and disarmed, %.1f s on the ground", p_.ground_time_s));
  if (!p_.serve_next_flight) return;
  release_client(now, "the flight has ended");
  // As at start-up: held at the initial state, disarmed, POSCTL; a new client must stream
  // setpoints for more than offboard_min_stream_s again before OFFBOARD.
  sim_.reset(x0_, cfg_.seed);
  autopilot_->reset();
  touched_down_ = false;
  physics_running_ = false;
  flight_ended_ = false;
  main_mode_ = kPx4MainModePosctl;
  sub_mode_ = 0;
  hold_position_ = x0_.segment<3>(sim::kPos);
  next_held_odom_ns_ = now;
  const Vec3 x = position();
  char where[96];
  std::snprintf(where, sizeof where, "[%.2f, %.2f, %.2f] m", x.x(), x.y(), x.z());
  event(now, "ready",
        std::string("ready for the next flight: held at the scenario's start ") + where +
            ", POSCTL, disarmed");
  send_heartbeat(now);
}

void SitlVehicle::step() {
  const std::int64_t now = clock_->now_ns();
  receive(now);
  if (has_client_ && !armed_ && !physics_running_ && !touched_down_ &&
      seconds(now - client_heard_ns_) > kClientIdleReleaseS) {
    release_client(now, "silent while the vehicle is held disarmed at the start");
  }
  // PX4's offboard-loss failsafe.
  if (main_mode_ == kPx4MainModeOffboard && armed_ &&
      seconds(now - last_setpoint_ns_) > p_.com_of_loss_t_s) {
    event(now, "offboard_loss",
          fmt("no setpoint for %.3f s (COM_OF_LOSS_T %.2f s)", seconds(now - last_setpoint_ns_),
              p_.com_of_loss_t_s));
    set_mode(kPx4MainModeAuto, kPx4AutoSubModeLand, now, "offboard loss failsafe");
  }
  if (!physics_running_ && !touched_down_ && armed_ && main_mode_ == kPx4MainModeOffboard) {
    physics_running_ = true;
    physics_t0_ns_ = now;
    sim_.reset(x0_, cfg_.seed);
    sim_.set_setpoint(
        {autopilot_->normalizer().normalize(cfg_.sim.vehicle.mass_kg * cfg_.sim.vehicle.gravity),
         Vec3::Zero()});
    event(now, "physics_start", "armed and OFFBOARD: physics runs");
  }
  if (physics_running_) {
    const auto target = static_cast<std::int64_t>(seconds(now - physics_t0_ns_) *
                                                  p_.realtime_factor * cfg_.sim.rates.physics_hz);
    for (int k = 0; physics_running_ && sim_.tick() < target && k < 500; ++k) physics_tick(now);
  } else if (now >= next_held_odom_ns_) {
    const std::int64_t period = 1'000'000'000 / cfg_.sim.rates.mocap_hz;
    next_held_odom_ns_ =
        now - next_held_odom_ns_ > period ? now + period : next_held_odom_ns_ + period;
    if (!paused_) {
      VehicleState s;
      s.x_W = position();
      s.q_WB = touched_down_ ? sim_.attitude()
                             : Quat(x0_(sim::kQuat), x0_(sim::kQuat + 1), x0_(sim::kQuat + 2),
                                    x0_(sim::kQuat + 3));
      send_odometry(s, now);
    }
  }
  if (touched_down_ && !armed_ && !flight_ended_ &&
      seconds(now - touchdown_ns_) >= p_.ground_time_s) {
    end_flight(now);
  }
  if (seconds(now - last_hb_ns_) >= p_.heartbeat_period_s) send_heartbeat(now);
  if (p_.timesync && has_client_ && timesync_.request_due(boot_ns(now))) {
    io_->send(sender_.pack(timesync_.make_request(boot_ns(now), client_sysid_, client_compid_)));
  }
}

}  // namespace supertwist::sitl
