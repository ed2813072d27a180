#include "supertwist/math/scalar_math.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace supertwist::math {
namespace {

TEST(ScalarMath, SigIsSignedSquareRoot) {
  EXPECT_DOUBLE_EQ(sig(4.0), 2.0);
  EXPECT_DOUBLE_EQ(sig(-0.25), -0.5);
  EXPECT_DOUBLE_EQ(sig(0.0), 0.0);
  EXPECT_DOUBLE_EQ(sig(2.0) * sig(2.0), 2.0);
}

TEST(ScalarMath, SignOfZeroIsZero) {
  EXPECT_EQ(sign(3.0), 1.0);
  EXPECT_EQ(sign(-1e-300), -1.0);
  EXPECT_EQ(sign(0.0), 0.0);
}

TEST(ScalarMath, WrapPiMapsIntoHalfOpenRange) {
  EXPECT_NEAR(wrap_pi(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_pi(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_pi(0.3 + 8 * kPi), 0.3, 1e-12);
  EXPECT_NEAR(wrap_pi(kPi), -kPi, 1e-12);
  for (Scalar a = -20.0; a < 20.0; a += 0.37) {
    const Scalar w = wrap_pi(a);
    EXPECT_GE(w, -kPi);
    EXPECT_LT(w, kPi);
    EXPECT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-12);
  }
}

TEST(ScalarMath, ClampAndFinite) {
  EXPECT_EQ(clamp(5.0, -1.0, 2.0), 2.0);
  EXPECT_EQ(clamp(-5.0, -1.0, 2.0), -1.0);
  EXPECT_EQ(clamp(0.5, -1.0, 2.0), 0.5);
  EXPECT_TRUE(all_finite(Vec3(1, 2, 3)));
  EXPECT_FALSE(all_finite(Vec3(1, std::numeric_limits<Scalar>::quiet_NaN(), 3)));
  EXPECT_FALSE(all_finite(std::numeric_limits<Scalar>::infinity()));
}

}  // namespace
}  // namespace supertwist::math
