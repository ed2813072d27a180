#include "supertwist/control/hover_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/control/thrust_normalizer.hpp"

namespace supertwist::control {
namespace {

TEST(HoverCalibrator, MedianOfTheSecondHalfOnly) {
  HoverCalibrator cal(0.28, 1.0, 10.0);  // 10 steps, the last 5 count
  // First half: a loss that would say 0.56 (f_th 10 N, 5 N lost); ignored.
  for (int k = 0; k < 5; ++k) cal.add(0.1 * k, 10.0, 5.0);
  // Second half: losses 2, 2, 1, 9, 2 N of 10 N -> 0.28 * 10 / 8 = 0.35 is the median (of both
  // halves too: settled).
  const Scalar losses[] = {2.0, 2.0, 1.0, 9.0, 2.0};
  for (int k = 0; k < 5; ++k) cal.add(0.5 + 0.1 * k, 10.0, losses[k]);
  cal.add(0.99, 10.0, std::numeric_limits<Scalar>::quiet_NaN());  // not finite: dropped
  const HoverCalibrationResult r = cal.finish();
  EXPECT_EQ(r.samples, 5u);
  EXPECT_DOUBLE_EQ(r.hover_thrust, 0.28 * 10.0 / 8.0);
  EXPECT_DOUBLE_EQ(r.deviation, 0.25);
  EXPECT_EQ(r.drift, 0.0);
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(r.refusal, HoverRefusal::kNone);
  EXPECT_EQ(refusal_text(r), "");
}

TEST(HoverCalibrator, EvenCountTakesTheMeanOfTheMiddleTwo) {
  HoverCalibrator cal(0.3, 1.0, 4.0);
  cal.add(0.5, 10.0, 0.0);   // 0.3
  cal.add(0.75, 10.0, 2.0);  // 0.375
  const HoverCalibrationResult r = cal.finish();
  EXPECT_EQ(r.samples, 2u);
  EXPECT_DOUBLE_EQ(r.hover_thrust, 0.5 * (0.3 + 0.375));
}

TEST(HoverCalibrator, RefusesMoreThan30PercentEitherWayAndNoEstimate) {
  {
    HoverCalibrator cal(0.28, 1.0, 10.0);
    cal.add(0.6, 10.0, 2.4);  // 0.28 / 0.76 = 0.368: +31.6 %
    const HoverCalibrationResult r = cal.finish();
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.refusal, HoverRefusal::kDeviation);
    EXPECT_EQ(refusal_text(r),
              "estimated hover thrust 0.3684 is +31.6 % from the configured 0.2800 (allowed "
              "within 30 %)");
  }
  {
    HoverCalibrator cal(0.28, 1.0, 10.0);
    cal.add(0.6, 10.0, -4.5);  // 0.28 / 1.45 = 0.193: -31.0 %
    EXPECT_EQ(cal.finish().refusal, HoverRefusal::kDeviation);
  }
  {
    HoverCalibrator cal(0.28, 1.0, 10.0);
    cal.add(0.6, 10.0, 2.2);  // 0.28 / 0.78 = 0.359: +28.2 %, inside
    EXPECT_TRUE(cal.finish().accepted);
  }
  {
    HoverCalibrator cal(0.28, 1.0, 10.0);
    cal.add(0.4, 10.0, 2.0);  // first half only
    const HoverCalibrationResult r = cal.finish();
    EXPECT_EQ(r.refusal, HoverRefusal::kNoEstimate);
    EXPECT_TRUE(std::isnan(r.hover_thrust));
    EXPECT_FALSE(r.accepted);
  }
  EXPECT_THROW(HoverCalibrator(1.0, 1.0, 10.0), std::invalid_argument);
  EXPECT_THROW(HoverCalibrator(0.3, 0.0, 10.0), std::invalid_argument);
}

TEST(HoverCalibrator, RefusesAnEstimateStillMovingOverTheWindow) {
  // Second half of a 2 s hover at 10 Hz: 10 steps; the loss grows 1.0 -> 1.9 N of 10 N.
  HoverCalibrator moving(0.28, 2.0, 10.0);
  for (int k = 0; k < 10; ++k) moving.add(1.0 + 0.1 * k, 10.0, 1.0 + 0.1 * k);
  const HoverCalibrationResult r = moving.finish();
  // Halves' medians: 0.28 / 0.88 = 0.3182 and 0.28 / 0.83 = 0.3373: +6.8 % of 0.28.
  EXPECT_NEAR(r.drift, (0.28 / 0.83 - 0.28 / 0.88) / 0.28, 1e-12);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.refusal, HoverRefusal::kNotSettled);
  EXPECT_EQ(refusal_text(r),
            "the estimate had not settled: it moved by +6.8 % of the configured 0.2800 over the "
            "hover's second half (allowed within 2 %); hover longer");
  // The same losses, settled within 2 %: 1.0 and 1.1 N alternating.
  HoverCalibrator settled(0.28, 2.0, 10.0);
  for (int k = 0; k < 10; ++k) settled.add(1.0 + 0.1 * k, 10.0, k % 2 == 0 ? 1.0 : 1.1);
  EXPECT_TRUE(settled.finish().accepted);
}

TEST(HoverCalibrator, KeepsNoMoreThanTheSecondHalfHolds) {
  HoverCalibrator cal(0.3, 1.0, 10.0);  // room for 5 + 2
  for (int k = 0; k < 100; ++k) cal.add(0.9, 10.0, 1.0);
  EXPECT_EQ(cal.finish().samples, 7u);
}

TEST(ThrustNormalizer, SetHoverThrustRescalesAndRefusesOutsideTheOpenUnitInterval) {
  ThrustNormalizer n;  // model 0.8 kg, hover 0.2803
  const Scalar w = 0.8 * 9.81;
  ASSERT_TRUE(n.set_hover_thrust(0.35));
  EXPECT_DOUBLE_EQ(n.normalize(w), 0.35);
  EXPECT_DOUBLE_EQ(n.params().hover_thrust, 0.35);
  EXPECT_FALSE(n.set_hover_thrust(1.0));
  EXPECT_FALSE(n.set_hover_thrust(0.0));
  EXPECT_FALSE(n.set_hover_thrust(std::numeric_limits<Scalar>::quiet_NaN()));
  EXPECT_DOUBLE_EQ(n.params().hover_thrust, 0.35);
}

TEST(FaultTolerantController, RecalibrateHoverKeepsTheThrottleAndResetsTheObserver) {
  FaultTolerantController c;
  const Scalar before = c.command().thrust_norm;  // M g at 0.2803
  ASSERT_TRUE(c.recalibrate_hover(0.35));
  // The last command's newtons in the new scale: the same normalised thrust.
  EXPECT_DOUBLE_EQ(c.normalizer().normalize(c.command().f_th_N), before);
  EXPECT_DOUBLE_EQ(c.normalizer().params().hover_thrust, 0.35);
  EXPECT_EQ(c.observer().output().compensated_N, 0.0);
  EXPECT_FALSE(c.recalibrate_hover(1.5));
  EXPECT_DOUBLE_EQ(c.normalizer().params().hover_thrust, 0.35);
}

}  // namespace
}  // namespace supertwist::control
