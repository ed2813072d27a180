#include "supertwist/control/fault_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "alloc_counter.hpp"

namespace supertwist::control {
namespace {

constexpr Scalar kHover = 0.8 * 9.81;  // M g [N]
constexpr Scalar kDt = 0.005;          // 200 Hz

/// Feeds `seconds` of loss(t) [fraction of M g] plus white noise of `sigma` (fraction) to the
/// alarm; returns the time of the first detection at or after `from` (NaN: none).
template <class Loss>
Scalar run_alarm(FaultAlarm& a, Scalar seconds, Loss loss, Scalar sigma, unsigned seed,
                 Scalar from = 0.0) {
  std::mt19937 gen(seed);
  std::normal_distribution<Scalar> noise(0.0, sigma);
  Scalar first = std::numeric_limits<Scalar>::quiet_NaN();
  for (int k = 0; k * kDt < seconds; ++k) {
    const Scalar t = k * kDt;
    const AlarmState& s = a.update((loss(t) + noise(gen)) * kHover, kDt);
    if (s.detected && t >= from && std::isnan(first)) first = t;
  }
  return first;
}

TEST(FaultAlarm, DetectsAStepOfTenPercentWithinAFewTenthsOfASecondAndReportsItsSize) {
  FaultAlarm a(AlarmParams{}, kHover);
  Scalar size = 0.0;
  int before = 0;
  std::mt19937 gen(3);
  std::normal_distribution<Scalar> noise(0.0, 0.01);
  Scalar detected_at = std::numeric_limits<Scalar>::quiet_NaN();
  for (int k = 0; k < 4000; ++k) {
    const Scalar t = k * kDt;
    const Scalar loss = t >= 10.0 ? 0.10 : 0.0;
    const AlarmState& s = a.update((loss + noise(gen)) * kHover, kDt);
    if (s.detected && t < 10.0) ++before;
    if (s.detected && t >= 10.0 && std::isnan(detected_at)) {
      detected_at = t;
      size = s.size;
    }
  }
  EXPECT_EQ(before, 0);
  ASSERT_FALSE(std::isnan(detected_at));
  EXPECT_LT(detected_at - 10.0, 0.3);
  EXPECT_NEAR(size, 0.10, 0.04);
  EXPECT_TRUE(a.state().raised);  // the fault lasts: it stays raised
  EXPECT_EQ(a.state().detections, 1U);
}

TEST(FaultAlarm, ClearsWithHysteresisOnceTheLossIsGoneForClearTime) {
  AlarmParams p;
  p.clear_time_s = 1.0;
  FaultAlarm a(p, kHover);
  Scalar cleared = std::numeric_limits<Scalar>::quiet_NaN();
  for (int k = 0; k < 6000; ++k) {
    const Scalar t = k * kDt;
    const Scalar loss = (t >= 10.0 && t < 20.0) ? 0.15 : 0.0;
    const AlarmState& s = a.update(loss * kHover, kDt);
    if (s.cleared) cleared = t;
    if (t > 10.5 && t < 20.0) {
      ASSERT_TRUE(s.raised) << t;  // held while the fault lasts
    }
  }
  ASSERT_FALSE(std::isnan(cleared));
  EXPECT_GT(cleared, 20.9);  // 1 s below clear * tau, after the filter's lag
  EXPECT_LT(cleared, 21.3);
  EXPECT_EQ(a.state().detections, 1U);
}

TEST(FaultAlarm, ASlowDriftLikeABatterysSagIsNotAFault) {
  FaultAlarm a(AlarmParams{}, kHover);
  // 30 % of the hover thrust over 600 s, with noise.
  EXPECT_TRUE(std::isnan(run_alarm(
      a, 600.0, [](Scalar t) { return 0.3 * t / 600.0; }, 0.01, 5)));
}

TEST(FaultAlarm, AnOffsetFromTheStartIsLearntDuringTheWarmup) {
  FaultAlarm a(AlarmParams{}, kHover);
  EXPECT_TRUE(std::isnan(run_alarm(
      a, 60.0, [](Scalar) { return 0.12; }, 0.005, 7)));
}

TEST(FaultAlarm, TheThresholdRisesWithTheNoiseSoThatNoiseAloneRaisesNothing) {
  // Noise with a 0.5 s correlation (turbulence-like), 4 % RMS: a fixed 5 % threshold would fire
  // within seconds.
  FaultAlarm a(AlarmParams{}, kHover);
  std::mt19937 gen(11);
  std::normal_distribution<Scalar> w(0.0, 1.0);
  Scalar x = 0.0;
  const Scalar rho = std::exp(-kDt / 0.5);
  int detections = 0;
  for (int k = 0; k < 200 * 600; ++k) {
    x = rho * x + std::sqrt(1.0 - rho * rho) * 0.04 * w(gen);
    detections += a.update(x * kHover, kDt).detected ? 1 : 0;
  }
  EXPECT_EQ(detections, 0);
  EXPECT_GT(a.state().threshold, 0.1);
  EXPECT_GT(a.state().noise, 0.01);
  // And a fixed threshold (noise_factor 0) does fire on the same noise.
  AlarmParams fixed;
  fixed.noise_factor = 0.0;
  FaultAlarm b(fixed, kHover);
  x = 0.0;
  gen.seed(11);
  detections = 0;
  for (int k = 0; k < 200 * 600; ++k) {
    x = rho * x + std::sqrt(1.0 - rho * rho) * 0.04 * w(gen);
    detections += b.update(x * kHover, kDt).detected ? 1 : 0;
  }
  EXPECT_GT(detections, 10);
}

TEST(FaultAlarm, AFallingLossIsNotADetectionAndNothingIsDetectedDuringTheWarmup) {
  FaultAlarm a(AlarmParams{}, kHover);
  EXPECT_TRUE(std::isnan(run_alarm(
      a, 30.0, [](Scalar t) { return t < 10.0 ? 0.2 : 0.0; }, 0.0, 1)));  // drops
  FaultAlarm b(AlarmParams{}, kHover);
  // A step inside the 2 s warm-up is learnt, not detected.
  EXPECT_TRUE(std::isnan(run_alarm(
      b, 30.0, [](Scalar t) { return t < 1.0 ? 0.0 : 0.2; }, 0.0, 1)));
}

TEST(FaultAlarm, IgnoresNonFiniteInputAndDoesNothingWhenDisabled) {
  FaultAlarm a(AlarmParams{}, kHover);
  for (int k = 0; k < 1000; ++k) a.update(0.0, kDt);
  const AlarmState before = a.state();
  a.update(std::numeric_limits<Scalar>::quiet_NaN(), kDt);
  a.update(std::numeric_limits<Scalar>::infinity(), kDt);
  a.update(0.0, std::numeric_limits<Scalar>::quiet_NaN());
  EXPECT_EQ(a.state().change, before.change);
  EXPECT_EQ(a.state().noise, before.noise);
  AlarmParams off;
  off.enabled = false;
  FaultAlarm b(off, kHover);
  EXPECT_TRUE(std::isnan(run_alarm(
      b, 30.0, [](Scalar t) { return t < 5.0 ? 0.0 : 0.5; }, 0.0, 1)));
  EXPECT_FALSE(b.state().raised);
}

TEST(FaultAlarm, RefusesBadParametersNamingThem) {
  AlarmParams p;
  p.noise_band_s = 20.0;  // longer than the window
  try {
    FaultAlarm a(p, kHover);
    FAIL();
  } catch (const fields::FieldError& e) {
    EXPECT_NE(std::string(e.what()).find("alarm.noise_band"), std::string::npos) << e.what();
  }
  AlarmParams q;
  q.threshold = 0.0;
  EXPECT_THROW(FaultAlarm(q, kHover), fields::FieldError);
  EXPECT_THROW(FaultAlarm(AlarmParams{}, 0.0), std::invalid_argument);
}

/// Faster than the defaults, so that the tests' numbers are short.
FailsafeParams quick() {
  FailsafeParams p;
  p.filter_s = 0.5;
  p.confirm_s = 0.5;
  return p;
}

TEST(ThrustMarginMonitor, TheMarginIsTheThrustLeftAboveHoverAsAFractionOfIt) {
  ThrustMarginMonitor m(quick(), kHover, 3.0 * kHover);
  for (int k = 0; k < 400; ++k) m.update(0.0, kHover, kDt);
  EXPECT_NEAR(m.margin(), 2.0, 1e-12);
  for (int k = 0; k < 2000; ++k) m.update(0.25 * kHover, kHover, kDt);  // dk 0.25
  EXPECT_NEAR(m.margin(), (3.0 * 0.75 - 1.0), 1e-6);
  EXPECT_FALSE(m.triggered());
  // A negative estimate (thrust to spare) promises nothing beyond the nominal margin.
  ThrustMarginMonitor n(quick(), kHover, 3.0 * kHover);
  for (int k = 0; k < 400; ++k) n.update(-0.5 * kHover, kHover, kDt);
  EXPECT_NEAR(n.margin(), 2.0, 1e-12);
}

TEST(ThrustMarginMonitor, ACreepingLossTriggersOnceBelowTheMarginThenTurnsToTheStoppingDescent) {
  const FailsafeParams p = quick();
  ThrustMarginMonitor m(p, kHover, 3.0 * kHover);
  Scalar triggered_at = std::numeric_limits<Scalar>::quiet_NaN();
  int triggers = 0;
  for (int k = 0; k * kDt < 40.0; ++k) {
    const Scalar t = k * kDt;
    const Scalar dk = 0.85 * t / 40.0;
    if (m.update(dk * kHover, kHover, kDt)) {
      ++triggers;
      triggered_at = t;
      EXPECT_EQ(m.reason(), FailsafeReason::kThrustMargin);
      EXPECT_DOUBLE_EQ(m.descent_speed(1.5), p.land_speed_mps);
    }
  }
  EXPECT_EQ(triggers, 1);
  // margin 1 at dk = 1/3: t = 15.7 s, plus the filter's lag and the confirmation.
  EXPECT_GT(triggered_at, 15.7);
  EXPECT_LT(triggered_at, 17.2);
  // At the end the margin is below the reserve: the stopping descent.
  EXPECT_EQ(m.reason(), FailsafeReason::kHoverOutOfReach);
  EXPECT_STREQ(failsafe_reason_name(m.reason()), "hover_out_of_reach");
}

TEST(ThrustMarginMonitor, TheStoppingDescentIsAsFastAsTheRemainingThrustCanStop) {
  FailsafeParams p;
  ThrustMarginMonitor m(p, kHover, 1.2 * kHover);  // margin 0.2 < reserve 0.25 from the start
  for (int k = 0; k < 200; ++k) m.update(0.0, kHover, kDt);
  ASSERT_EQ(m.reason(), FailsafeReason::kHoverOutOfReach);
  const Scalar a = 0.2 * kGravity * p.braking;
  EXPECT_NEAR(m.descent_speed(2.0), std::sqrt(0.25 + 2.0 * a * 2.0), 1e-9);
  EXPECT_DOUBLE_EQ(m.descent_speed(0.0), p.land_speed_mps);
  EXPECT_DOUBLE_EQ(m.descent_speed(1000.0), p.max_descent_speed_mps);
  // No thrust left above hover: nothing to brake with, the landing speed.
  ThrustMarginMonitor n(p, kHover, 0.9 * kHover);
  for (int k = 0; k < 200; ++k) n.update(0.0, kHover, kDt);
  EXPECT_DOUBLE_EQ(n.descent_speed(2.0), p.land_speed_mps);
}

TEST(ThrustMarginMonitor, DisabledItWatchesButNeverTriggers) {
  FailsafeParams p;
  p.enabled = false;
  ThrustMarginMonitor m(p, kHover, 3.0 * kHover);
  for (int k = 0; k < 2000; ++k) EXPECT_FALSE(m.update(0.9 * kHover, kHover, kDt));
  EXPECT_FALSE(m.triggered());
  EXPECT_LT(m.margin(), 0.0);
}

TEST(ThrustMarginMonitor, RefusesBadParametersNamingThem) {
  FailsafeParams p;
  p.hover_reserve = 1.5;  // above the margin
  try {
    ThrustMarginMonitor m(p, kHover, 3.0 * kHover);
    FAIL();
  } catch (const fields::FieldError& e) {
    EXPECT_NE(std::string(e.what()).find("failsafe.hover_reserve"), std::string::npos) << e.what();
  }
  FailsafeParams q;
  q.max_descent_speed_mps = 0.1;
  EXPECT_THROW(ThrustMarginMonitor(q, kHover, 3.0 * kHover), fields::FieldError);
  EXPECT_THROW(ThrustMarginMonitor(FailsafeParams{}, kHover, 0.0), std::invalid_argument);
}

TEST(FaultMonitor, StepsAllocateNothingAndStayFinite) {
  FaultAlarm a(AlarmParams{}, kHover);
  ThrustMarginMonitor m(FailsafeParams{}, kHover, 3.0 * kHover);
  const test::AllocationCounter allocations;
  for (int k = 0; k < 20000; ++k) {
    const Scalar f = (k % 7 == 0) ? std::numeric_limits<Scalar>::quiet_NaN() : 0.01 * (k % 50);
    a.update(f, kDt);
    m.update(f, kHover, kDt);
    (void)m.descent_speed(1.0);
  }
  EXPECT_EQ(allocations.count(), 0U);
  EXPECT_TRUE(std::isfinite(a.state().change));
  EXPECT_TRUE(std::isfinite(a.state().threshold));
  EXPECT_TRUE(std::isfinite(m.margin()));
}

}  // namespace
}  // namespace supertwist::control
