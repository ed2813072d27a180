#include "supertwist/control/thrust_normalizer.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace supertwist::control {
namespace {

TEST(ThrustNormalizer, HoverWeightMapsToHoverThrust) {
  const ThrustNormalizer n;
  EXPECT_NEAR(n.normalize(0.80 * kGravity), 0.80 * kGravity / 28.0, 1e-15);
  EXPECT_NEAR(n.to_newtons(n.params().hover_thrust), 0.80 * kGravity, 1e-12);
  EXPECT_NEAR(n.normalize(4.0), 4.0 / 28.0, 1e-15);  // linear: 28 N at full thrust
}

TEST(ThrustNormalizer, ClampsToLimitsAndNeverEmitsNonFinite) {
  const ThrustNormalizer n;
  EXPECT_EQ(n.normalize(1e6), 0.95);
  EXPECT_EQ(n.normalize(-3.0), 0.02);
  EXPECT_EQ(n.normalize(std::numeric_limits<Scalar>::quiet_NaN()), 0.02);
  EXPECT_NEAR(n.max_newtons(), 0.95 * 28.0, 1e-9);
}

TEST(ThrustNormalizer, RejectsBadParameters) {
  ThrustNormalizerParams p;
  p.hover_thrust = 1.5;
  EXPECT_THROW(ThrustNormalizer({}, p), std::invalid_argument);
  p = {};
  p.min_thrust = 0.9;
  p.max_thrust = 0.5;
  EXPECT_THROW(ThrustNormalizer({}, p), std::invalid_argument);
}

}  // namespace
}  // namespace supertwist::control
