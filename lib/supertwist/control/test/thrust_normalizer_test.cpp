#include "supertwist/control/thrust_normalizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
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

TEST(ThrustNormalizer, EffectiveHoverThrustUndoesAnEffectivenessLoss) {
  // Motors 20 % weaker than the normaliser believes: at hover the vehicle needs 0.2803 / 0.8.
  const Scalar h = 0.2803;
  const Scalar mg = 0.80 * kGravity;
  const Scalar u = h / 0.8;  // what actually hovers
  const Scalar f_th = u * mg / h;
  const Scalar loss = 0.2 * f_th;  // the motors make 80 % of f_th = M g
  EXPECT_NEAR(effective_hover_thrust(h, f_th, loss), 0.350375, 1e-12);
  EXPECT_DOUBLE_EQ(effective_hover_thrust(h, mg, 0.0), h);
  EXPECT_LT(effective_hover_thrust(h, mg, -1.0), h);  // a thrust gain: less is needed
  EXPECT_TRUE(std::isnan(effective_hover_thrust(h, mg, mg)));
  EXPECT_TRUE(std::isnan(effective_hover_thrust(h, std::nan(""), 0.0)));
}

}  // namespace
}  // namespace supertwist::control
