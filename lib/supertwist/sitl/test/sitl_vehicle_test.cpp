#include "supertwist/sitl/sitl_vehicle.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "supertwist/experiment/closed_loop.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/math/rotation.hpp"

namespace supertwist::sitl {
namespace {

using namespace mavlink;  // the MAVLink vocabulary: messages, codec, PacketIo, Clock

inline constexpr UdpAddress kBridgeAddr{0x7F000001, 50000};  // the client's end
inline constexpr UdpAddress kVehicleAddr{0x7F000001, 14540};

/// examples/fly_short.yaml (20 s abrupt additive, fault 5-16 s, compensation off at 12 s).
experiment::Scenario short_scenario() {
  const std::string path = std::string(SUPERTWIST_SOURCE_DIR) + "/examples/fly_short.yaml";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  return experiment::parse_scenario(text.str(), path);
}

/// The vehicle `supertwist sitl` makes of scenario `s` (apps/supertwist/sitl_command.cpp does the
/// same).
SitlVehicleConfig vehicle_of(const experiment::Scenario& s) {
  SitlVehicleConfig v;
  v.sim = s.config.sim;
  const auto traj = s.trajectory.make();
  v.initial = experiment::ClosedLoop(s.config, *traj).initial_state();  // the same start as `run`
  v.seed = s.config.seed;
  v.motor_faults = s.config.motor_faults;
  v.autopilot = s.config.controller;
  return v;
}

/// A scripted offboard client for the vehicle: setpoints and commands, and what comes back.
struct Client {
  explicit Client(const SitlParams& p = {})
      : scenario(short_scenario()),
        me(kBridgeAddr),
        them(kVehicleAddr),
        vehicle(vehicle_of(scenario), p, them, clock) {
    me.connect(&them);
    them.connect(&me);
  }
  void setpoint(float thrust) {
    SetAttitudeTarget m = rates_thrust_setpoint({Vec3::Zero(), thrust}, 1, 1, 0);
    me.send(sender.pack(m));
  }
  void command(std::uint16_t cmd, float p1, float p2, float p3 = 0) {
    CommandLong c;
    c.command = cmd;
    c.param1 = p1;
    c.param2 = p2;
    c.param3 = p3;
    c.target_system = 1;
    c.target_component = 1;
    me.send(sender.pack(c));
  }
  /// Steps the vehicle for `s` seconds at 1 kHz, streaming setpoints every `sp_period_ms` (0:
  /// none).
  void run(double s, int sp_period_ms) {
    for (int k = 0; k < static_cast<int>(s * 1000); ++k) {
      clock.advance(1'000'000);
      ++ms;
      if (sp_period_ms > 0 && ms % sp_period_ms == 0) setpoint(0.28F);
      vehicle.step();
      drain();
    }
  }
  void drain() {
    std::array<std::uint8_t, 2048> buf{};
    for (UdpReceive r = me.poll(buf); r.size > 0; r = me.poll(buf)) {
      parser.feed(std::span<const std::uint8_t>(buf.data(), r.size), [&](const Frame& f) {
        if (f.msgid == CommandAck::kSpec.id) {
          CommandAck a;
          decode(f, a);
          acks.push_back(a);
        } else if (f.msgid == Heartbeat::kSpec.id) {
          decode(f, last_hb);
          ++heartbeats;
        } else if (f.msgid == Odometry::kSpec.id) {
          ++odometry;
        }
      });
    }
  }
  const SitlEvent* find(const std::string& name) const {
    for (const SitlEvent& e : vehicle.events()) {
      if (e.name == name) return &e;
    }
    return nullptr;
  }
  experiment::Scenario scenario;
  ManualClock clock;
  MemoryPacketIo me, them;
  SitlVehicle vehicle;
  Sender sender{245, 191};
  Parser parser;
  std::vector<CommandAck> acks;
  Heartbeat last_hb{};
  int heartbeats = 0, odometry = 0;
  long ms = 0;
};

TEST(SitlVehicle, HeartbeatCarriesPx4ModeAndArmedBit) {
  Client c;
  c.run(1.2, 0);
  EXPECT_GE(c.heartbeats, 2);
  EXPECT_EQ(c.last_hb.autopilot, kMavAutopilotPx4);
  EXPECT_EQ(c.last_hb.type, kMavTypeQuadrotor);
  EXPECT_EQ(px4_main_mode(c.last_hb), kPx4MainModePosctl);
  EXPECT_FALSE(is_armed(c.last_hb));
  // ODOMETRY at the mocap rate (120 Hz) while held.
  EXPECT_NEAR(c.odometry, 1.2 * 120, 3);
}

TEST(SitlVehicle, AcceptsOffboardOnlyAfterMoreThanOneSecondOfSetpoints) {
  Client c;
  c.run(0.6, 20);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeOffboard);
  c.run(0.01, 20);
  ASSERT_EQ(c.acks.size(), 1U);
  EXPECT_EQ(c.acks[0].result, kMavResultDenied);
  EXPECT_NE(c.vehicle.main_mode(), kPx4MainModeOffboard);
  // A 2 Hz trickle (gap 0.6 s > 0.5 s) never qualifies.
  c.run(2.0, 600);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeOffboard);
  c.run(0.01, 0);
  ASSERT_EQ(c.acks.size(), 2U);
  EXPECT_EQ(c.acks[1].result, kMavResultDenied);
  c.run(1.1, 20);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeOffboard);
  c.run(0.01, 20);
  ASSERT_EQ(c.acks.size(), 3U);
  EXPECT_EQ(c.acks[2].result, kMavResultAccepted);
  EXPECT_EQ(c.vehicle.main_mode(), kPx4MainModeOffboard);
  EXPECT_TRUE(is_offboard(c.last_hb)) << "mode change announced at once";
}

TEST(SitlVehicle, OffboardLossLandsAfterComOfLossTAndDisarmsOnTheGround) {
  SitlParams p;
  p.serve_next_flight = false;  // stay on the ground to be looked at
  Client c(p);
  c.run(1.2, 5);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeOffboard);
  c.command(kMavCmdComponentArmDisarm, 1, 0);
  c.run(1.0, 5);
  ASSERT_TRUE(c.vehicle.flying());
  c.command(kMavCmdComponentArmDisarm, 0, 0);  // disarm in the air: refused
  c.run(0.01, 5);
  EXPECT_EQ(c.acks.back().result, kMavResultDenied);
  const std::int64_t last_sp = c.clock.now_ns();
  c.run(3.0, 0);
  const SitlEvent* loss = c.find("offboard_loss");
  ASSERT_NE(loss, nullptr);
  EXPECT_NEAR(static_cast<double>(loss->mono_ns - last_sp) * 1e-9, 1.0, 0.002);
  EXPECT_EQ(c.vehicle.main_mode(), kPx4MainModeAuto);
  EXPECT_EQ(c.vehicle.sub_mode(), kPx4AutoSubModeLand);
  c.run(6.0, 0);
  EXPECT_TRUE(c.vehicle.touched_down());
  EXPECT_FALSE(c.vehicle.armed());
  EXPECT_LT(std::abs(c.vehicle.simulator().velocity().z()), 1.5) << "landed, not dropped";
}

TEST(SitlVehicle, UniformMotorLossReducesThrustAtTheMotors) {
  SitlParams p;
  p.uniform_motor_loss = 0.1;
  p.uniform_motor_loss_start_s = 0.5;
  Client c(p);
  c.run(1.2, 5);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeOffboard);
  c.command(kMavCmdComponentArmDisarm, 1, 0);
  c.run(1.0, 5);
  const Vec4 e = c.vehicle.simulator().plant_input().motor_effectiveness;
  EXPECT_NEAR(e.sum(), 4 * 0.9, 1e-12);
}

TEST(SitlVehicle, MotorFaultPeriodRepeatsTheSchedule) {
  SitlParams p;
  p.uniform_motor_loss = 0.1;  // plateau 0.6-0.8 s of every second (0.1 s ramps)
  p.uniform_motor_loss_start_s = 0.5;
  p.uniform_motor_loss_end_s = 0.9;
  p.motor_fault_period_s = 1.0;
  Client c(p);
  c.run(1.2, 5);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeOffboard);
  c.command(kMavCmdComponentArmDisarm, 1, 0);
  auto sum = [&] { return c.vehicle.simulator().plant_input().motor_effectiveness.sum(); };
  c.run(0.7, 5);  // physics t ~ 0.7
  EXPECT_NEAR(sum(), 4 * 0.9, 1e-12);
  c.run(0.5, 5);  // ~ 1.2: between windows
  EXPECT_NEAR(sum(), 4.0, 1e-12);
  c.run(0.5, 5);  // ~ 1.7: the second window
  EXPECT_NEAR(sum(), 4 * 0.9, 1e-12);
  p.motor_fault_period_s = -1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

/// Streams setpoints, asks for OFFBOARD and arms: the physics starts.
void take_off(Client& c) {
  c.run(1.2, 5);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeOffboard);
  c.command(kMavCmdComponentArmDisarm, 1, 0);
  c.run(0.01, 5);
  ASSERT_TRUE(c.vehicle.flying());
}

TEST(SitlVehicle, AfterALandingItIsResetForTheNextFlight) {
  SitlParams p;
  p.uniform_motor_loss = 0.02;  // from physics t = 0.3 s: must start again with the next flight
  p.uniform_motor_loss_start_s = 0.3;
  Client c(p);
  const Vec3 start = c.vehicle.position();
  take_off(c);
  c.run(0.5, 5);
  EXPECT_NEAR(c.vehicle.simulator().plant_input().motor_effectiveness.sum(), 4 * 0.98, 1e-12);
  c.run(8.0, 0);  // the client goes silent: offboard loss, AUTO.LAND, touchdown
  const SitlEvent* land = c.find("mode_land");
  const SitlEvent* down = c.find("touchdown");
  const SitlEvent* ended = c.find("flight_ended");
  ASSERT_NE(land, nullptr);
  ASSERT_NE(down, nullptr);
  ASSERT_NE(ended, nullptr);
  // Disarmed at the touchdown; the flight ends ground_time_s (0.5 s) later.
  EXPECT_NEAR(static_cast<double>(ended->mono_ns - down->mono_ns) * 1e-9, 0.5, 0.0011);
  EXPECT_GT(down->mono_ns, land->mono_ns);
  const SitlEvent* ready = c.find("ready");
  ASSERT_NE(ready, nullptr);
  EXPECT_NE(ready->text.find("ready for the next flight"), std::string::npos) << ready->text;
  EXPECT_EQ(c.vehicle.flights_ended(), 1);
  EXPECT_FALSE(c.vehicle.touched_down());
  EXPECT_FALSE(c.vehicle.flying());
  EXPECT_FALSE(c.vehicle.armed());
  EXPECT_EQ(c.vehicle.main_mode(), kPx4MainModePosctl);
  EXPECT_EQ(px4_main_mode(c.last_hb), kPx4MainModePosctl) << "announced at once";
  EXPECT_EQ(c.vehicle.position(), start);
  EXPECT_DOUBLE_EQ(c.vehicle.simulator().time(), 0.0);
  // A new client: OFFBOARD only after a new stream of more than 1 s.
  c.acks.clear();
  c.run(0.3, 5);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeOffboard);
  c.run(0.01, 5);
  ASSERT_EQ(c.acks.size(), 1U);
  EXPECT_EQ(c.acks[0].result, kMavResultDenied);
  take_off(c);
  EXPECT_NEAR(c.vehicle.simulator().plant_input().motor_effectiveness.sum(), 4.0, 1e-12)
      << "the motor-fault schedule starts again with the flight";
  c.run(0.5, 5);
  EXPECT_NEAR(c.vehicle.simulator().plant_input().motor_effectiveness.sum(), 4 * 0.98, 1e-12);
  EXPECT_NEAR((c.vehicle.position() - start).norm(), 0.0, 0.3);
}

TEST(SitlVehicle, WithoutServeNextFlightItStaysWhereItLanded) {
  SitlParams p;
  p.serve_next_flight = false;
  Client c(p);
  take_off(c);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeAuto, kPx4AutoSubModeLand);
  ASSERT_TRUE([&] {
    for (int k = 0; k < 8000; ++k) {
      if (c.vehicle.touched_down()) return true;
      c.run(0.001, 5);  // the client keeps streaming while it lands
    }
    return false;
  }());
  c.run(0.45, 5);
  EXPECT_EQ(c.vehicle.flights_ended(), 0) << "not before 0.5 s on the ground";
  c.run(0.1, 5);
  EXPECT_EQ(c.vehicle.flights_ended(), 1);
  EXPECT_TRUE(c.vehicle.touched_down()) << "serve_next_flight = false: stays where it landed";
  EXPECT_EQ(c.find("ready"), nullptr);
  c.run(2.0, 0);
  EXPECT_EQ(c.vehicle.flights_ended(), 1) << "a flight ends once";
}

TEST(SitlVehicle, PausedStreamSendsNoOdometry) {
  Client c;
  c.run(0.5, 0);
  c.vehicle.set_stream_paused(true);
  const int before = c.odometry;
  c.run(0.5, 0);
  EXPECT_EQ(c.odometry, before);
  ASSERT_NE(c.find("odometry_paused"), nullptr);
}

inline constexpr UdpAddress kStrangerAddr{0x7F000001, 14999};

/// Sends `msg` to the vehicle as `sysid` from `from`.
template <class M>
void inject(Client& c, const M& msg, std::uint8_t sysid, const UdpAddress& from) {
  std::array<std::uint8_t, kMaxFrameLength> buf{};
  const std::size_t n = encode_frame(msg, {0, sysid, 190}, buf);
  c.them.inject(std::span<const std::uint8_t>(buf.data(), n), from);
}

CommandLong arm_command(float p1, float p2 = 0) {
  CommandLong c;
  c.command = kMavCmdComponentArmDisarm;
  c.param1 = p1;
  c.param2 = p2;
  c.target_system = 1;
  c.target_component = 1;
  return c;
}

TEST(SitlVehicle, LocksToItsFirstClientAndObeysNobodyElse) {
  Client c;
  c.run(0.2, 0);
  EXPECT_FALSE(c.vehicle.has_client());
  EXPECT_FALSE(c.them.peer_locked);
  // Nobody can lock it with an implausible sysid (0, or the vehicle's own), nor with a command.
  inject(c, rates_thrust_setpoint({Vec3::Zero(), 0.3}, 1, 1, 0), 0, kStrangerAddr);
  inject(c, rates_thrust_setpoint({Vec3::Zero(), 0.3}, 1, 1, 0), 1, kStrangerAddr);
  inject(c, arm_command(1), 250, kStrangerAddr);
  c.run(0.01, 0);
  EXPECT_FALSE(c.vehicle.has_client());
  EXPECT_EQ(c.vehicle.link_stats().before_client, 3U);
  EXPECT_EQ(c.vehicle.link_stats().rejected_commands, 1U);
  EXPECT_FALSE(c.vehicle.armed());
  // The first setpoint with a plausible sysid locks the client.
  c.run(0.1, 5);
  ASSERT_TRUE(c.vehicle.has_client());
  EXPECT_EQ(c.vehicle.client_address(), kBridgeAddr);
  EXPECT_TRUE(c.them.peer_locked);
  EXPECT_EQ(c.them.locked_peer, kBridgeAddr);
  ASSERT_NE(c.find("client"), nullptr);
  EXPECT_EQ(c.vehicle.link_stats().clients, 1U);
  // A second client, and commands from another address or another sysid: ignored, unanswered.
  const SitlLinkStats before = c.vehicle.link_stats();
  c.acks.clear();
  Heartbeat hb;
  hb.type = 6;
  inject(c, hb, 250, kStrangerAddr);
  inject(c, arm_command(1), 250, kStrangerAddr);
  inject(c, arm_command(1), 245, kStrangerAddr);  // the client's sysid, from elsewhere
  {
    std::array<std::uint8_t, kMaxFrameLength> buf{};
    const std::size_t n = encode_frame(arm_command(1), {0, 250, 190}, buf);    // another sysid,
    c.them.inject(std::span<const std::uint8_t>(buf.data(), n), kBridgeAddr);  // client's address
  }
  c.run(0.05, 5);
  const SitlLinkStats after = c.vehicle.link_stats();
  EXPECT_FALSE(c.vehicle.armed());
  EXPECT_TRUE(c.acks.empty());
  EXPECT_EQ(after.foreign_address, before.foreign_address + 3);
  EXPECT_EQ(after.foreign_system, before.foreign_system + 1);
  EXPECT_EQ(after.rejected_commands, before.rejected_commands + 1);
  EXPECT_EQ(after.clients, 1U);
  EXPECT_EQ(c.vehicle.client_address(), kBridgeAddr);
  // The client itself is obeyed.
  c.command(kMavCmdComponentArmDisarm, 1, 0);
  c.run(0.01, 5);
  EXPECT_TRUE(c.vehicle.armed());
  ASSERT_EQ(c.acks.size(), 1U);
  EXPECT_EQ(c.acks[0].result, kMavResultAccepted);
}

TEST(SitlVehicle, EmptyDatagramsDoNotHideTheClientsCommands) {
  Client c;
  c.run(0.1, 5);
  for (int i = 0; i < 100; ++i) c.them.inject(std::span<const std::uint8_t>(), kStrangerAddr);
  c.command(kMavCmdComponentArmDisarm, 1, 0);
  c.acks.clear();
  c.run(0.001, 0);  // one step
  EXPECT_TRUE(c.vehicle.armed());
  ASSERT_EQ(c.acks.size(), 1U);
  EXPECT_EQ(c.vehicle.link_stats().empty, 100U);
  EXPECT_TRUE(c.them.inbox().empty());
}

TEST(SitlVehicle, ReleasesTheLockWhenTheFlightEndsForTheNextClient) {
  Client c;
  take_off(c);
  c.run(8.0, 0);  // silent: offboard loss, AUTO.LAND, touchdown, the flight ends
  ASSERT_NE(c.find("flight_ended"), nullptr);
  const SitlEvent* released = c.find("client_released");
  ASSERT_NE(released, nullptr);
  EXPECT_NE(released->text.find("the flight has ended"), std::string::npos) << released->text;
  EXPECT_FALSE(c.vehicle.has_client());
  EXPECT_FALSE(c.them.peer_locked);
  // Another client from another address now locks it.
  inject(c, rates_thrust_setpoint({Vec3::Zero(), 0.3}, 1, 1, 0), 250, kStrangerAddr);
  c.run(0.01, 0);
  ASSERT_TRUE(c.vehicle.has_client());
  EXPECT_EQ(c.vehicle.client_address(), kStrangerAddr);
  EXPECT_EQ(c.vehicle.link_stats().clients, 2U);
}

TEST(SitlVehicle, ReleasesAClientSilentOnTheGround) {
  Client c;
  c.run(0.3, 5);
  ASSERT_TRUE(c.vehicle.has_client());
  c.run(kClientIdleReleaseS - 0.1, 0);
  EXPECT_TRUE(c.vehicle.has_client());
  c.run(0.2, 0);
  EXPECT_FALSE(c.vehicle.has_client());
  const SitlEvent* released = c.find("client_released");
  ASSERT_NE(released, nullptr);
  EXPECT_NE(released->text.find("silent"), std::string::npos) << released->text;
}

TEST(SitlVehicle, ObeysANamedGroundStationFromAnyAddressWithoutAnswering) {
  SitlParams p;
  p.gcs_sysid = 255;
  Client c(p);
  c.run(0.2, 5);
  c.acks.clear();
  inject(c, arm_command(1), 255, kStrangerAddr);  // the pilot arms
  inject(c, arm_command(1), 254, kStrangerAddr);  // not the ground station
  c.run(0.01, 5);
  EXPECT_TRUE(c.vehicle.armed());
  EXPECT_TRUE(c.acks.empty()) << "the vehicle answers its client only";
  EXPECT_EQ(c.vehicle.link_stats().gcs_commands, 1U);
  EXPECT_EQ(c.vehicle.link_stats().foreign_address, 1U);
  EXPECT_EQ(c.vehicle.client_address(), kBridgeAddr);
}

TEST(SitlVehicle, FliesAttitudeSetpointsAndRateSetpoints) {
  Client c;
  c.run(1.2, 5);
  c.command(kMavCmdDoSetMode, 1, kPx4MainModeOffboard);
  c.command(kMavCmdComponentArmDisarm, 1, 0);
  c.run(0.2, 5);
  ASSERT_EQ(c.vehicle.simulator().setpoint_mode(), sim::SetpointMode::kRates);
  // An attitude setpoint (type_mask 3): flown by the attitude controller, q and the yaw-rate
  // feed-forward back in our frames.
  AttitudeThrust a;
  a.q_WB_d = math::quaternion_from_euler(Vec3(0.1, -0.05, 0.3));
  a.yaw_rate = 0.2;
  a.thrust = 0.29;
  const int before = static_cast<int>(c.vehicle.simulator().tick());
  for (int k = 0; k < 300; ++k) {
    c.me.send(c.sender.pack(attitude_thrust_setpoint(a, 1, 1, 0)));
    c.clock.advance(1'000'000);
    c.vehicle.step();
    c.drain();
  }
  ASSERT_GT(static_cast<int>(c.vehicle.simulator().tick()), before);  // physics ran
  const sim::Simulator& s = c.vehicle.simulator();
  ASSERT_EQ(s.setpoint_mode(), sim::SetpointMode::kAttitude);
  EXPECT_LT(s.attitude_setpoint().q_WB_d.angularDistance(a.q_WB_d), 1e-6);
  EXPECT_NEAR(s.attitude_setpoint().yaw_rate_ff, 0.2, 1e-6);
  EXPECT_NEAR(s.setpoint().thrust, 0.29, 1e-6);
  // The vehicle has rolled towards the setpoint's roll (0.1 rad) in 0.3 s.
  EXPECT_GT(s.euler().x(), 0.05);
  // A non-finite attitude setpoint is dropped; a rate setpoint (type_mask 128) is flown again.
  AttitudeThrust bad = a;
  bad.thrust = std::numeric_limits<Scalar>::quiet_NaN();
  c.me.send(c.sender.pack(attitude_thrust_setpoint(bad, 1, 1, 0)));
  c.run(0.001, 0);
  EXPECT_NEAR(c.vehicle.simulator().setpoint().thrust, 0.29, 1e-6);
  c.run(0.05, 5);
  EXPECT_EQ(c.vehicle.simulator().setpoint_mode(), sim::SetpointMode::kRates);
}

}  // namespace
}  // namespace supertwist::sitl
