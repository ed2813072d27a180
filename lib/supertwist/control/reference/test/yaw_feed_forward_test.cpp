#include "supertwist/control/reference/yaw_feed_forward.hpp"

#include <gtest/gtest.h>

namespace supertwist::control {
namespace {

TEST(YawFeedForward, IsTheReferencesYawRateFromTheSecondPeriodOn) {
  YawFeedForward ff;
  EXPECT_EQ(ff.update(0.3, 0.005), 0.0);  // nothing to difference yet
  EXPECT_NEAR(ff.update(0.3 + 0.5 * 0.005, 0.005), 0.5, 1e-12);
  EXPECT_NEAR(ff.update(0.3 + 0.5 * 0.005 - 0.2 * 0.01, 0.01), -0.2, 1e-12);
  EXPECT_EQ(ff.update(0.3, 0.005, false), 0.0);     // a break: no rate across it
  EXPECT_NEAR(ff.update(0.31, 0.005), 2.0, 1e-12);  // but the yaw is remembered
  EXPECT_EQ(ff.update(0.32, 0.0), 0.0);             // no time between: no rate
  ff.reset();
  EXPECT_EQ(ff.update(1.0, 0.005), 0.0);
}

TEST(YawFeedForward, WrapsAcrossPiAndStaysWithinPx4sLimit) {
  YawFeedForward ff;
  (void)ff.update(kPi - 0.001, 0.005);
  EXPECT_NEAR(ff.update(-kPi + 0.001, 0.005), 0.002 / 0.005, 1e-9);  // +0.4 rad/s, not -1256
  (void)ff.update(0.0, 0.005);                                       // a jump of pi: clipped
  EXPECT_EQ(ff.update(3.0, 0.005), YawFeedForward::kMaxYawRate);
  EXPECT_EQ(ff.update(0.0, 0.005), -YawFeedForward::kMaxYawRate);
}

}  // namespace
}  // namespace supertwist::control
