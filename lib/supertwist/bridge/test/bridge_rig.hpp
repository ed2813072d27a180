// Test rig: an OffboardBridge and a SitlVehicle on in-memory datagram queues and one manual clock,
// stepped in lock-step (vehicle every 1 ms, bridge every controller period).
#pragma once

#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "supertwist/bridge/offboard_bridge.hpp"
#include "supertwist/experiment/closed_loop.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/mavlink/codec.hpp"
#include "supertwist/sitl/sitl_vehicle.hpp"

namespace supertwist::bridge::testing {

using namespace mavlink;  // the MAVLink vocabulary: messages, codec, PacketIo, Clock

inline constexpr UdpAddress kBridgeAddr{0x7F000001, 50000};
inline constexpr UdpAddress kVehicleAddr{0x7F000001, 14540};
inline constexpr UdpAddress kStrangerAddr{0x7F000001, 14999};

/// A PacketIo that records the message ids (and the frames) it sends, then forwards them.
class RecordingIo final : public PacketIo {
 public:
  struct Sent {
    std::int64_t t_ns;
    Frame frame;
  };
  RecordingIo(PacketIo& inner, const Clock& clock) : inner_(inner), clock_(clock) {}
  bool send(std::span<const std::uint8_t> d) noexcept override {
    parser_.feed(d, [&](const Frame& f) { sent.push_back({clock_.now_ns(), f}); });
    return inner_.send(d);
  }
  UdpReceive poll(std::span<std::uint8_t> b) noexcept override { return inner_.poll(b); }
  std::vector<Sent> sent;

 private:
  PacketIo& inner_;
  const Clock& clock_;
  Parser parser_;
};

/// The mission `supertwist fly` flies for scenario `s` (apps/supertwist/fly_command.cpp does the
/// same).
inline Mission mission_of(const experiment::Scenario& s) {
  Mission m;
  m.name = s.name;
  m.trajectory = s.trajectory.make();
  m.controller_kind = s.config.controller_kind;
  m.controller = s.config.controller;
  m.pid = s.config.pid;
  m.fault = s.config.fault;
  m.compensation = s.config.compensation;
  m.alarm = s.config.alarm;
  m.failsafe = s.config.failsafe;
  m.controller_hz = s.config.sim.rates.controller_hz;
  m.duration_s = s.config.duration_s;
  m.attitude_setpoints = s.config.setpoint == experiment::SetpointInterface::kAttitude;
  return m;
}

/// The simulated vehicle `supertwist sitl` makes of scenario `s` (apps/supertwist/sitl_command.cpp
/// does the same).
inline sitl::SitlVehicleConfig vehicle_of(const experiment::Scenario& s) {
  sitl::SitlVehicleConfig v;
  v.sim = s.config.sim;
  const auto traj = s.trajectory.make();
  v.initial = experiment::ClosedLoop(s.config, *traj).initial_state();  // the same start as `run`
  v.seed = s.config.seed;
  v.motor_faults = s.config.motor_faults;
  v.autopilot = s.config.controller;
  return v;
}

/// examples/fly_short.yaml (20 s abrupt additive, fault 5-16 s, compensation off at 12 s), with
/// `extra` YAML lines appended.
inline experiment::Scenario short_scenario(const std::string& extra = "") {
  const std::string path = std::string(SUPERTWIST_SOURCE_DIR) + "/examples/fly_short.yaml";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  return experiment::parse_scenario(text.str() + extra, path);
}

/// The vehicle's parameters in the rig: the pilot's ground station (sysid 255, kStrangerAddr in the
/// tests) may command it, as a PX4 pilot can.
inline sitl::SitlParams with_pilot_gcs(sitl::SitlParams sp = {}) {
  sp.gcs_sysid = 255;
  return sp;
}

struct Rig {
  explicit Rig(const experiment::Scenario& s, OffboardBridgeParams bp = {},
               sitl::SitlParams sp = with_pilot_gcs())
      : scenario(s),
        bridge_end(kBridgeAddr),
        vehicle_end(kVehicleAddr),
        recorder(bridge_end, clock),
        vehicle(vehicle_of(scenario), sp, vehicle_end, clock),
        bridge(mission_of(scenario), bp, recorder, clock) {
    bridge_end.connect(&vehicle_end);
    vehicle_end.connect(&bridge_end);
    period_ms = static_cast<int>(bridge.period_ns() / 1'000'000);
  }
  /// Advances by `seconds` in 1 ms steps; the bridge steps every period unless bridge_alive is
  /// false.
  void run_for(double seconds) {
    const auto n = static_cast<long>(seconds * 1000.0 + 0.5);
    for (long k = 0; k < n; ++k) {
      clock.advance(1'000'000);
      ++ms;
      vehicle.step();
      if (bridge_alive && ms % period_ms == 0 && !bridge.finished()) bridge.step();
    }
  }
  /// Runs until pred() or `max_s` seconds; returns whether pred() held.
  template <class Pred>
  bool run_until(Pred pred, double max_s) {
    for (long k = 0; k < static_cast<long>(max_s * 1000); ++k) {
      if (pred()) return true;
      run_for(0.001);
    }
    return pred();
  }
  [[nodiscard]] double now_s() const { return static_cast<double>(clock.now_ns()) * 1e-9; }
  const BridgeEvent* find(BridgeEventKind k) const {
    for (const BridgeEvent& e : bridge.events()) {
      if (e.kind == k) return &e;
    }
    return nullptr;
  }
  /// Sends `msg` to the bridge as if `from` (sysid/compid) had sent it from `addr`.
  template <class M>
  void inject_to_bridge(const M& msg, std::uint8_t sysid, std::uint8_t compid,
                        const UdpAddress& addr) {
    std::array<std::uint8_t, kMaxFrameLength> buf{};
    const std::size_t n = encode_frame(msg, {0, sysid, compid}, buf);
    bridge_end.inject(std::span<const std::uint8_t>(buf.data(), n), addr);
  }
  template <class M>
  void inject_to_vehicle(const M& msg, std::uint8_t sysid, std::uint8_t compid,
                         const UdpAddress& addr) {
    std::array<std::uint8_t, kMaxFrameLength> buf{};
    const std::size_t n = encode_frame(msg, {0, sysid, compid}, buf);
    vehicle_end.inject(std::span<const std::uint8_t>(buf.data(), n), addr);
  }

  experiment::Scenario scenario;
  ManualClock clock;
  MemoryPacketIo bridge_end;
  MemoryPacketIo vehicle_end;
  RecordingIo recorder;
  sitl::SitlVehicle vehicle;
  OffboardBridge bridge;
  int period_ms = 5;
  long ms = 0;
  bool bridge_alive = true;
};

}  // namespace supertwist::bridge::testing
