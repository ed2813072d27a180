#include "supertwist/math/aerodynamics.hpp"

#include <gtest/gtest.h>

#include "supertwist/math/rotation.hpp"

namespace supertwist::math {
namespace {

TEST(Aerodynamics, LiftAndDragMatchEquation1b) {
  const Vec3 v(3.0, 0.0, 4.0);  // |v| = 5
  const Vec3 L = lift_W(v, 1.2);
  EXPECT_DOUBLE_EQ(L.x(), 0.0);
  EXPECT_DOUBLE_EQ(L.y(), 0.0);
  EXPECT_DOUBLE_EQ(L.z(), 1.2 * 25.0);
  const Vec3 D = drag_W(v, 0.04);
  EXPECT_DOUBLE_EQ(D.x(), 0.04 * 5.0 * 3.0);
  EXPECT_DOUBLE_EQ(D.z(), 0.04 * 5.0 * 4.0);
  EXPECT_LT((aero_force_W(v, {1.2, 0.04}) - (L + D)).norm(), 1e-15);
}

TEST(Aerodynamics, BodyProjectionIsTransposedRotation) {
  const Vec3 v(0.5, -0.2, 0.1);
  const Mat3 R = rotation_from_euler(Vec3(0.1, 0.2, 0.3));
  const Vec3 F_B = aero_force_B(R, v, {1.2, 0.04});
  EXPECT_LT((R * F_B - aero_force_W(v, {1.2, 0.04})).norm(), 1e-15);
  EXPECT_EQ(aero_force_W(Vec3::Zero(), {1.2, 0.04}), Vec3::Zero());
}

}  // namespace
}  // namespace supertwist::math
