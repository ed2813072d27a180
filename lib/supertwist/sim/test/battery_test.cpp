// The battery: its LiPo curve, the hover power it was calibrated on, the charge it loses, the
// thrust its sag takes away, PX4's compensation scale, and a simulator whose default (no battery)
// is untouched.
#include "supertwist/sim/battery.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "supertwist/sim/simulator.hpp"

namespace supertwist::sim {
namespace {

TEST(Battery, LipoCurveIsMonotoneBetweenItsEnds) {
  EXPECT_DOUBLE_EQ(lipo_open_circuit_voltage(1.0), 4.2);
  EXPECT_DOUBLE_EQ(lipo_open_circuit_voltage(0.0), 3.27);
  EXPECT_DOUBLE_EQ(lipo_open_circuit_voltage(2.0), 4.2);  // clamped
  EXPECT_DOUBLE_EQ(lipo_open_circuit_voltage(-1.0), 3.27);
  EXPECT_NEAR(lipo_open_circuit_voltage(0.15), 3.71, 1e-12);
  for (Scalar s = 0.0; s < 1.0; s += 0.01)
    EXPECT_LT(lipo_open_circuit_voltage(s), lipo_open_circuit_voltage(s + 0.01)) << s;
}

TEST(Battery, HoverDrawsItsPowerAndTheChargeGoesAsTheCurrent) {
  BatteryParams p;
  p.enabled = true;
  const Scalar hover_F = 0.8 * 9.81 / 4.0;
  Battery b(p, hover_F);
  const Vec4 hover = Vec4::Constant(hover_F);
  b.step(hover, 0.01);
  // P = V I = 150 W, V = 4 * 4.2 - I R.
  EXPECT_NEAR(b.voltage() * b.current(), 150.0, 1e-9);
  EXPECT_NEAR(b.voltage(), 16.8 - b.current() * 0.06, 1e-12);
  EXPECT_GT(b.current(), 9.0);  // 150 W at about 16.25 V
  EXPECT_LT(b.current(), 9.5);
  // Ten minutes of hover: the charge used is the integral of the current; 1500 mAh at about
  // 9.5 A lasts about 9.5 min, so the pack ends empty and the thrust at full throttle falls.
  Scalar charge_As = 0.0, last_ratio = b.thrust_ratio();
  const Scalar dt = 0.01;
  for (int k = 0; k < 60000; ++k) {
    charge_As += b.current() * dt;
    b.step(hover, dt);
    EXPECT_LE(b.thrust_ratio(), last_ratio + 1e-12);
    last_ratio = b.thrust_ratio();
  }
  EXPECT_NEAR(b.used_mAh(), charge_As / 3.6, 1e-6);
  EXPECT_EQ(b.soc(), 0.0);
  const Scalar v_end = 4.0 * 3.27 - b.current() * 0.06;
  EXPECT_NEAR(b.voltage(), v_end, 1e-9);
  EXPECT_NEAR(b.thrust_ratio(), (v_end / 16.8) * (v_end / 16.8), 1e-12);
  EXPECT_LT(b.thrust_ratio(), 0.62);
  EXPECT_EQ(b.px4_scale(), 1.0);  // no compensation asked for
}

TEST(Battery, Px4ScaleIsChargedOverCellVoltageClampedTo1And13) {
  BatteryParams p;
  p.enabled = true;
  p.px4_compensation = true;
  const Scalar hover_F = 0.8 * 9.81 / 4.0;
  Battery full(p, hover_F);
  for (int k = 0; k < 100; ++k) full.step(Vec4::Constant(hover_F), 0.01);
  EXPECT_EQ(full.px4_scale(), 1.0);  // 4.05 over about 4.1 V a cell: below 1, clamped
  p.initial_charge = 0.05;
  Battery low(p, hover_F);
  for (int k = 0; k < 1000; ++k) low.step(Vec4::Constant(hover_F), 0.01);  // 10 s: filter settled
  EXPECT_NEAR(low.px4_scale(), 4.05 / low.cell_voltage(), 0.01);           // the filter lags 1 s
  EXPECT_GT(low.px4_scale(), 1.1);
  p.initial_charge = 0.0;
  p.internal_resistance_ohm = 1.0;  // sagging to 2.6 V a cell: clamped at 1.3
  Battery empty(p, hover_F);
  for (int k = 0; k < 1000; ++k) empty.step(Vec4::Constant(hover_F), 0.01);
  EXPECT_EQ(empty.px4_scale(), 1.3);
}

TEST(SimulatorBattery, SagTakesThrustAwayAndNoBatteryIsAsBefore) {
  const State x0 =
      make_state({0, 0, 1.5}, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Constant(1.962));
  SimulatorParams p;
  p.sensors = SensorParams::noiseless();
  Simulator ideal(p, x0, 1);
  p.battery.enabled = true;
  p.battery.initial_charge = 0.1;
  Simulator sag(p, x0, 1);
  p.battery.px4_compensation = true;
  Simulator comp(p, x0, 1);
  for (Simulator* s : {&ideal, &sag, &comp}) s->set_setpoint({0.28, Vec3::Zero()});
  for (int k = 0; k < 3000; ++k) {
    ideal.step();
    sag.step();
    comp.step();
  }
  // At 10 % charge the motors give (3.69 * 4 - I R)^2 / 16.8^2, about 0.73, of their thrust.
  const Scalar r = sag.battery().thrust_ratio();
  EXPECT_GT(r, 0.70);
  EXPECT_LT(r, 0.77);
  EXPECT_NEAR(sag.motor_thrust().sum(), r * ideal.motor_thrust().sum(), 0.02);
  EXPECT_GT(comp.motor_thrust().sum(), sag.motor_thrust().sum() * 1.05);  // compensated, in part
  EXPECT_LT(comp.motor_thrust().sum(), ideal.motor_thrust().sum());
  EXPECT_EQ(ideal.battery().px4_scale(), 1.0);
}

}  // namespace
}  // namespace supertwist::sim
