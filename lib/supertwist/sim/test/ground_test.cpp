// The ground: a gentle touchdown rests the vehicle (level, at rest, at the ground's height) until
// its thrust lifts it; a fast or tilted one is a hard touchdown left as integrated; a vehicle that
// starts on the ground rests there; without contact (sitl) the plant passes through as before.
#include <gtest/gtest.h>

#include <cmath>

#include "supertwist/math/rotation.hpp"
#include "supertwist/sim/simulator.hpp"

namespace supertwist::sim {
namespace {

SimulatorParams with_ground(Scalar height = 0.0) {
  SimulatorParams p;
  p.sensors = SensorParams::noiseless();
  p.vehicle.lift = LiftLaw::kHorizontal;
  p.ground.contact = true;
  p.ground.height_m = height;
  return p;
}

/// Dropped from `h` above the ground with the motors off, yawed 0.3 rad and tilted `tilt_deg`.
Simulator dropped(const SimulatorParams& p, Scalar h, Scalar tilt_deg = 0.0) {
  const State x0 = make_state({0.0, 0.0, p.ground.height_m + h}, Vec3::Zero(),
                              {tilt_deg * kPi / 180.0, 0.0, 0.3}, Vec3::Zero(), Vec4::Zero());
  Simulator s(p, x0, 1);
  s.set_setpoint({0.0, Vec3::Zero()});
  return s;
}

TEST(Ground, AGentleTouchdownRestsTheVehicleLevelWithItsYaw) {
  const SimulatorParams p = with_ground(2.0);
  Simulator s = dropped(p, 0.03);  // sqrt(2 g 0.03) = 0.77 m/s at the ground
  while (s.last_touchdown().tick < 0 && s.tick() < 2000) s.step();
  const Touchdown& t = s.last_touchdown();
  ASSERT_GE(t.tick, 0);
  EXPECT_FALSE(t.hard);
  EXPECT_NEAR(t.speed_mps, std::sqrt(2.0 * p.vehicle.gravity * 0.03), 0.02);
  EXPECT_NEAR(t.tilt_rad, 0.0, 1e-9);
  EXPECT_TRUE(s.on_ground());
  for (int i = 0; i < 500; ++i) s.step();  // resting: pushed down by its weight, held
  EXPECT_TRUE(s.on_ground());
  EXPECT_EQ(s.position().z(), 2.0);
  EXPECT_EQ(s.velocity(), Vec3::Zero());
  EXPECT_NEAR(s.euler().z(), 0.3, 1e-12);
  EXPECT_EQ(s.last_touchdown().tick, t.tick);  // no new touchdown while resting
  // Full thrust lifts it off.
  s.set_setpoint({0.9, Vec3::Zero()});
  for (int i = 0; i < 300; ++i) s.step();
  EXPECT_FALSE(s.on_ground());
  EXPECT_GT(s.position().z(), 2.0);
}

TEST(Ground, FastOrTiltedTouchdownsAreHardAndLeftAsIntegrated) {
  const SimulatorParams p = with_ground();
  Simulator fast = dropped(p, 0.1);  // 1.4 m/s
  while (fast.last_touchdown().tick < 0 && fast.tick() < 2000) fast.step();
  EXPECT_TRUE(fast.last_touchdown().hard);
  EXPECT_GT(fast.last_touchdown().speed_mps, 1.0);
  EXPECT_FALSE(fast.on_ground());
  EXPECT_LT(fast.position().z(), 0.0);  // as integrated: just below
  EXPECT_GT(fast.position().z(), -0.01);
  Simulator tilted = dropped(p, 0.03, 40.0);  // slow but 40 deg tilted
  while (tilted.last_touchdown().tick < 0 && tilted.tick() < 2000) tilted.step();
  EXPECT_TRUE(tilted.last_touchdown().hard);
  EXPECT_NEAR(tilted.last_touchdown().tilt_rad, 40.0 * kPi / 180.0, 1e-3);
  Simulator tilted_ok = dropped(p, 0.03, 25.0);
  while (tilted_ok.last_touchdown().tick < 0 && tilted_ok.tick() < 2000) tilted_ok.step();
  EXPECT_FALSE(tilted_ok.last_touchdown().hard);
  EXPECT_NEAR(tilted_ok.euler().x(), 0.0, 1e-12);  // it rests level
}

TEST(Ground, AVehicleThatStartsOnTheGroundRestsAndWithoutContactFallsThrough) {
  SimulatorParams p = with_ground();
  Simulator s = dropped(p, -0.5);  // below the ground: put on it
  EXPECT_TRUE(s.on_ground());
  EXPECT_EQ(s.position().z(), 0.0);
  for (int i = 0; i < 1000; ++i) s.step();
  EXPECT_TRUE(s.on_ground());
  EXPECT_EQ(s.last_touchdown().tick, -1);  // resting is not a touchdown
  p.ground.contact = false;
  Simulator through = dropped(p, 0.03);
  for (int i = 0; i < 1000; ++i) through.step();
  EXPECT_LT(through.position().z(), -1.0);
  EXPECT_EQ(through.last_touchdown().tick, -1);
}

}  // namespace
}  // namespace supertwist::sim
