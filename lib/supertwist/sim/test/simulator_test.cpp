#include "supertwist/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"

namespace supertwist::sim {
namespace {

State hover_state(const SimulatorParams& p, const Vec3& pos) {
  return make_state(pos, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(),
                    Vec4::Constant(p.vehicle.mass_kg * p.vehicle.gravity / 4.0));
}

TEST(Simulator, HoverAtHoverThrottleWithoutNoiseDriftsLessThan1mmIn10s) {
  SimulatorParams p;
  p.sensors = SensorParams::noiseless();
  const Vec3 x0(0.5, -0.5, 1.5);
  Simulator sim(p, hover_state(p, x0), 1);
  sim.set_setpoint({p.vehicle.hover_thrust(), Vec3::Zero()});
  for (int k = 0; k < 10000; ++k) sim.step();
  EXPECT_NEAR(sim.time(), 10.0, 1e-12);
  const Scalar drift = (sim.position() - x0).norm();
  std::printf("hover drift after 10 s: %.3e m\n", drift);
  EXPECT_LT(drift, 1e-3);
  EXPECT_LT(sim.velocity().norm(), 1e-4);
}

TEST(Simulator, MocapDeliversSamplesAfterTheLatency) {
  SimulatorParams p;
  p.sensors = SensorParams::noiseless();
  p.vehicle.aero.c_lift = 0.0;
  p.vehicle.aero.c_drag = 0.0;
  const State x0 = make_state({0, 0, 100}, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Zero());
  Simulator sim(p, x0, 1);
  sim.set_setpoint({0.0, Vec3::Zero()});  // motors off: free fall, z(t) = 100 - g t^2 / 2
  int delivered = 0;
  for (int k = 0; k < 1000; ++k) {
    const SensorEvents ev = sim.sample_sensors();
    if (ev.mocap_delivered) {
      ++delivered;
      const MocapSample& m = sim.mocap();
      EXPECT_EQ(m.tick, sim.tick() - 10);  // 10 ms latency at 1 kHz
      const Scalar ts = static_cast<Scalar>(m.tick) * 1e-3;
      EXPECT_NEAR(m.x_W.z(), 100.0 - 0.5 * kGravity * ts * ts, 1e-9);
      EXPECT_NEAR(m.v_W.z(), -kGravity * ts, 1e-9);
    }
    sim.advance();
  }
  EXPECT_EQ(delivered,
            119);  // 120 samples taken in ticks 0..999, the last (tick 992) not yet delivered
}

TEST(Simulator, SensorNoiseHasTheConfiguredStandardDeviations) {
  SimulatorParams p;
  p.sensors.gyro.sigma_radps = 0.0;  // keep the plant exactly at hover
  Simulator sim(p, hover_state(p, {0, 0, 1}), 3);
  sim.set_setpoint({p.vehicle.hover_thrust(), Vec3::Zero()});
  Scalar sx = 0.0, sv = 0.0, sa = 0.0;
  int n = 0;
  for (int k = 0; k < 60000; ++k) {
    if (sim.sample_sensors().mocap_delivered) {
      const MocapSample& m = sim.mocap();
      sx += (m.x_W - Vec3(0, 0, 1)).squaredNorm();
      sv += m.v_W.squaredNorm();
      sa += m.euler.head<2>().squaredNorm();  // roll, pitch of a small rotation ~ its x, y parts
      ++n;
    }
    sim.advance();
  }
  EXPECT_GT(n, 7000);
  EXPECT_NEAR(std::sqrt(sx / (3 * n)), 1e-3, 0.05e-3);
  EXPECT_NEAR(std::sqrt(sv / (3 * n)), 0.01, 0.0005);
  EXPECT_NEAR(std::sqrt(sa / (2 * n)), 0.2 * kPi / 180.0, 0.05 * 0.2 * kPi / 180.0);

  SimulatorParams g;
  g.sensors = SensorParams::noiseless();
  g.sensors.gyro.sigma_radps = 0.005;
  g.vehicle.gravity = 0.0;
  Simulator s2(g, make_state({0, 0, 1}, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Zero()), 4);
  Scalar sg = 0.0, sg_mean = 0.0;
  for (int k = 0; k < 20000; ++k) {  // motors idle, no gravity: true rate stays ~0
    s2.sample_sensors();
    sg += (s2.gyro() - s2.omega()).squaredNorm();
    sg_mean += (s2.gyro() - s2.omega()).sum();
    s2.advance();
  }
  EXPECT_NEAR(std::sqrt(sg / (3 * 20000)), 0.005, 0.0002);
  EXPECT_NEAR(sg_mean / (3 * 20000), 0.0, 1e-4);
}

TEST(Simulator, PhysicsStepAllocatesNothing) {
  SimulatorParams p;
  Simulator sim(p, hover_state(p, {0, 0, 1}), 1);
  sim.set_setpoint({p.vehicle.hover_thrust(), Vec3(0.1, -0.1, 0.2)});
  sim.step();
  const supertwist::test::AllocationCounter counter;
  for (int k = 0; k < 2000; ++k) sim.step();
  EXPECT_EQ(counter.count(), 0u);
}

TEST(Simulator, SmallerPhysicsStepGivesTheSameFlight) {
  // 4 kHz physics (inner loop still 1 kHz) vs 1 kHz: RK4 converged, the trajectories agree.
  auto fly = [](int physics_hz) {
    SimulatorParams p;
    p.sensors = SensorParams::noiseless();
    p.rates.physics_hz = physics_hz;
    Simulator sim(p, hover_state(p, {0, 0, 1}), 1);
    sim.set_setpoint({0.35, Vec3(0.5, -0.3, 0.2)});
    while (sim.time() < 1.0 - 1e-12) sim.step();
    return Vec3(sim.position());
  };
  const Vec3 a = fly(1000), b = fly(4000);
  EXPECT_GT((a - Vec3(0, 0, 1)).norm(), 0.05);  // it moved
  EXPECT_LT((a - b).norm(), 1e-6);
}

TEST(Simulator, InvalidParamsThrow) {
  SimulatorParams p;
  p.rates.inner_loop_hz = 5000;
  EXPECT_THROW(Simulator(p, State::Zero(), 1), std::invalid_argument);
  SimulatorParams q;
  q.sensors.mocap.latency_s = 0.9;  // > 62 samples in flight at 120 Hz
  EXPECT_THROW(Simulator(q, State::Zero(), 1), std::invalid_argument);
}

}  // namespace
}  // namespace supertwist::sim
