#include "supertwist/sim/mixer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "supertwist/sim/quadrotor_model.hpp"
#include "supertwist/sim/vehicle_params.hpp"

namespace supertwist::sim {
namespace {

constexpr Scalar kS = 0.70710678118654752;

// Torques recovered from relative thrusts, in mixer units.
Vec3 recovered(const Vec4& t) {
  const Vec4 sx = QuadrotorModel::motor_x_sign(), sy = QuadrotorModel::motor_y_sign();
  const Vec4 sz = QuadrotorModel::motor_yaw_sign();
  return {sy.dot(t) / (4.0 * kS), -sx.dot(t) / (4.0 * kS), sz.dot(t) / 4.0};
}

TEST(Mixer, CollectiveThrustIsLinearInForceThroughInverseCurve) {
  Mixer m(0.3);
  for (Scalar T : {0.0, 0.1, 0.2803, 0.5, 0.9, 1.0}) {
    const MixerOutput& o = m.mix(T, Vec3::Zero());
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(thrust_curve(o.throttle()(i), 0.3), T, 1e-14);
  }
  const MixerOutput& o = m.mix(0.2803, Vec3::Zero());
  EXPECT_GT(o.throttle()(0), 0.2803);  // the curve is convex: throttle above relative thrust
}

TEST(Mixer, UnsaturatedTorquesAreAllocatedExactly) {
  Mixer m(0.3);
  const Vec3 tau(0.1, -0.05, 0.08);
  const MixerOutput& o = m.mix(0.4, tau);
  EXPECT_NEAR((recovered(o.rel_thrust) - tau).norm(), 0.0, 1e-14);
  EXPECT_NEAR(o.rel_thrust.mean(), 0.4, 1e-14);
  EXPECT_FALSE(o.saturated_positive.any());
  EXPECT_FALSE(o.saturated_negative.any());
}

TEST(Mixer, ThrottlesStayInUnitIntervalUnderSaturatingDemands) {
  Mixer m(0.3);
  int n = 0;
  for (Scalar T = -0.5; T <= 1.5; T += 0.1) {
    for (Scalar r = -3.0; r <= 3.0; r += 0.5) {
      for (Scalar p = -3.0; p <= 3.0; p += 0.5) {
        for (Scalar y = -3.0; y <= 3.0; y += 0.5) {
          const MixerOutput& o = m.mix(T, {r, p, y});
          for (int i = 0; i < 4; ++i) {
            ASSERT_GE(o.throttle()(i), 0.0);
            ASSERT_LE(o.throttle()(i), 1.0);
            ASSERT_GE(o.rel_thrust(i), 0.0);
            ASSERT_LE(o.rel_thrust(i), 1.0);
          }
          ++n;
        }
      }
    }
  }
  EXPECT_GT(n, 40000);
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const MixerOutput& o = m.mix(nan, Vec3::Zero());
  EXPECT_EQ(o.throttle(), Vec4::Zero());
}

TEST(Mixer, RollPitchKeepPriorityOverYaw) {
  Mixer m(0.3);
  // roll 0.4 + pitch 0.2 leave some room; full yaw does not fit.
  const MixerOutput& o = m.mix(0.5, {0.4, 0.2, 1.0});
  const Vec3 got = recovered(o.rel_thrust);
  EXPECT_NEAR(got.x(), 0.4, 1e-12);  // roll fully allocated
  EXPECT_NEAR(got.y(), 0.2, 1e-12);  // pitch fully allocated
  EXPECT_LT(got.z(), 1.0);           // yaw clipped
  EXPECT_GT(got.z(), 0.0);           // but still as much as fits
  EXPECT_TRUE(o.saturated_positive(2));
  EXPECT_FALSE(o.saturated_positive(0));
  EXPECT_NEAR(got.z(), 0.5 - 0.6 * kS, 1e-12);  // yaw used the headroom: motor 1 reaches 0
  EXPECT_NEAR(o.rel_thrust.minCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(o.rel_thrust.mean(), 0.5, 1e-12);  // yaw never changes the collective
}

TEST(Mixer, RollPitchBeyondRangeAreScaledKeepingDirection) {
  Mixer m(0.3);
  const MixerOutput& o = m.mix(0.5, {1.0, 0.5, 0.5});
  const Vec3 got = recovered(o.rel_thrust);
  EXPECT_NEAR(got.x() / got.y(), 2.0, 1e-12);                                  // direction kept
  EXPECT_NEAR(o.rel_thrust.maxCoeff() - o.rel_thrust.minCoeff(), 1.0, 1e-12);  // full range used
  EXPECT_NEAR(got.z(), 0.0, 1e-12);  // no room left for yaw
  EXPECT_TRUE(o.saturated_positive(0));
  EXPECT_TRUE(o.saturated_positive(1));
  EXPECT_TRUE(o.saturated_positive(2));
}

TEST(Mixer, CollectiveIsShiftedToKeepRollAuthorityAtHighThrust) {
  Mixer m(0.3);
  const MixerOutput& o = m.mix(0.95, {0.4, 0.0, 0.0});
  EXPECT_NEAR(recovered(o.rel_thrust).x(), 0.4, 1e-12);
  EXPECT_NEAR(o.rel_thrust.maxCoeff(), 1.0, 1e-12);
  EXPECT_NEAR(o.collective, 1.0 - 2.0 * kS * 0.4 / 2.0, 1e-12);
}

// The four throttles are computed in SIMD lanes; each is what inverse_thrust_curve() gives for its
// motor's relative thrust, bit for bit, saturated or not, for every thrust model factor.
TEST(Mixer, ThrottlesAreTheScalarInverseCurveBitForBit) {
  std::uint64_t lcg = 99;
  auto uniform = [&lcg](Scalar lo, Scalar hi) {
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<Scalar>(lcg >> 11) * 0x1.0p-53;
  };
  for (const Scalar f : {0.0, 0.3, 0.7, 1.0}) {
    Mixer m(f);
    for (int k = 0; k < 20000; ++k) {
      const MixerOutput& o = m.mix(
          uniform(-0.2, 1.2), Vec3(uniform(-1.5, 1.5), uniform(-1.5, 1.5), uniform(-1.5, 1.5)));
      for (int i = 0; i < 4; ++i) {
        const Scalar want = std::clamp(inverse_thrust_curve(o.rel_thrust(i), f), 0.0, 1.0);
        ASSERT_EQ(o.throttle()(i), want) << "f " << f << " motor " << i;
      }
    }
  }
}

}  // namespace
}  // namespace supertwist::sim
