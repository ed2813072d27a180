#include "supertwist/mavlink/frame_conversion.hpp"

#include <gtest/gtest.h>

#include <random>

#include "supertwist/math/rotation.hpp"

namespace supertwist::mavlink {
namespace {

constexpr Scalar kTol = 1e-12;

// q and -q are the same rotation.
::testing::AssertionResult same_rotation(const Quat& a, const Quat& b, Scalar tol = kTol) {
  const Scalar d = std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
  if (d <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "quaternions differ by " << d << ": (" << a.coeffs().transpose() << ") vs ("
         << b.coeffs().transpose() << ")";
}

Quat from_euler(Scalar roll, Scalar pitch, Scalar yaw) {
  return math::quaternion_from_euler(Vec3(roll, pitch, yaw));
}

TEST(FrameConversion, WorldVectorsSwapXYAndFlipZ) {
  EXPECT_EQ(ned_from_enu(Vec3(1, 2, 3)), Vec3(2, 1, -3));
  EXPECT_EQ(enu_from_ned(Vec3(2, 1, -3)), Vec3(1, 2, 3));
  // 1 m north and 1 m up in ENU is 1 m north and -1 m down in NED.
  EXPECT_EQ(ned_from_enu(Vec3(0, 1, 1)), Vec3(1, 0, -1));
}

TEST(FrameConversion, BodyVectorsFlipYAndZ) {
  EXPECT_EQ(frd_from_flu(Vec3(1, 2, 3)), Vec3(1, -2, -3));
  EXPECT_EQ(flu_from_frd(Vec3(1, -2, -3)), Vec3(1, 2, 3));
}

TEST(FrameConversion, VectorRoundTripsAreExact) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<Scalar> u(-100, 100);
  for (int i = 0; i < 100; ++i) {
    const Vec3 v(u(rng), u(rng), u(rng));
    EXPECT_EQ(enu_from_ned(ned_from_enu(v)), v);
    EXPECT_EQ(ned_from_enu(enu_from_ned(v)), v);
    EXPECT_EQ(flu_from_frd(frd_from_flu(v)), v);
  }
}

TEST(FrameConversion, YawKnownValues) {
  EXPECT_NEAR(yaw_ned_from_enu(0.0), kPi / 2, kTol);             // facing east
  EXPECT_NEAR(yaw_ned_from_enu(kPi / 2), 0.0, kTol);             // facing north
  EXPECT_NEAR(std::abs(yaw_ned_from_enu(-kPi / 2)), kPi, kTol);  // facing south
  EXPECT_NEAR(yaw_ned_from_enu(kPi), -kPi / 2, kTol);            // facing west
  EXPECT_NEAR(yaw_enu_from_ned(0.0), kPi / 2, kTol);
  for (Scalar y = -3.1; y < 3.1; y += 0.1)
    EXPECT_NEAR(yaw_enu_from_ned(yaw_ned_from_enu(y)), y, kTol);
}

TEST(FrameConversion, LevelFacingEastIsNedYawNinety) {
  const Quat q_NED_FRD = q_ned_frd_from_enu_flu(Quat::Identity());
  EXPECT_TRUE(same_rotation(q_NED_FRD, from_euler(0, 0, kPi / 2)));
}

TEST(FrameConversion, FacingNorthIsNedIdentity) {
  const Quat q_ENU_FLU = from_euler(0, 0, kPi / 2);  // yawed 90 deg left from east: north
  EXPECT_TRUE(same_rotation(q_ned_frd_from_enu_flu(q_ENU_FLU), Quat::Identity()));
  EXPECT_TRUE(same_rotation(q_enu_flu_from_ned_frd(Quat::Identity()), q_ENU_FLU));
}

TEST(FrameConversion, PitchedAndRolledKeepTheirPhysicalMeaning) {
  // Nose up by 0.3 rad is a pitch of -0.3 about FLU's y-left axis and +0.3 about FRD's y-right.
  const Vec3 e_pitch = euler_ned_frd_from_enu_flu(Vec3(0, -0.3, kPi / 2));
  EXPECT_NEAR(e_pitch.x(), 0.0, kTol);
  EXPECT_NEAR(e_pitch.y(), 0.3, kTol);
  EXPECT_NEAR(e_pitch.z(), 0.0, kTol);
  // The nose points up in both descriptions.
  const Quat q_ENU_FLU = from_euler(0, -0.3, kPi / 2);
  EXPECT_GT((q_ENU_FLU * Vec3::UnitX()).z(), 0.0);
  EXPECT_LT((q_ned_frd_from_enu_flu(q_ENU_FLU) * Vec3::UnitX()).z(), 0.0);
  // Right wing down: about x-forward, FLU rolls its y-left axis up and FRD its y-right axis down,
  // one and the same motion, so roll keeps its sign.
  const Quat q_roll = from_euler(0.2, 0, kPi / 2);
  EXPECT_GT((q_roll * Vec3::UnitY()).z(), 0.0);  // left wing up (ENU z +)
  const Vec3 e_roll = euler_ned_frd_from_enu_flu(Vec3(0.2, 0, kPi / 2));
  EXPECT_NEAR(e_roll.x(), 0.2, kTol);
  const Quat q_roll_ned = q_ned_frd_from_enu_flu(q_roll);
  EXPECT_GT((q_roll_ned * Vec3::UnitY()).z(), 0.0);  // right wing points down (NED z +)
}

TEST(FrameConversion, QuaternionMapsBodyVectorsConsistently) {
  // The defining property: converting a body vector then rotating it equals rotating it then
  // converting the result, for every attitude.
  std::mt19937 rng(2);
  std::normal_distribution<Scalar> n(0, 1);
  for (int i = 0; i < 200; ++i) {
    const Quat q_ENU_FLU = Quat(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Quat q_NED_FRD = q_ned_frd_from_enu_flu(q_ENU_FLU);
    const Vec3 b_FLU(n(rng), n(rng), n(rng));
    const Vec3 lhs = q_NED_FRD * frd_from_flu(b_FLU);
    const Vec3 rhs = ned_from_enu(q_ENU_FLU * b_FLU);
    ASSERT_LT((lhs - rhs).norm(), 1e-12);
    ASSERT_NEAR(q_NED_FRD.norm(), 1.0, 1e-14);
    ASSERT_TRUE(same_rotation(q_enu_flu_from_ned_frd(q_NED_FRD), q_ENU_FLU));
  }
}

TEST(FrameConversion, EulerAnglesFollowRollSamePitchNegatedYawComplemented) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<Scalar> roll(-3.0, 3.0), pitch(-1.4, 1.4), yaw(-3.0, 3.0);
  for (int i = 0; i < 200; ++i) {
    const Vec3 e(roll(rng), pitch(rng), yaw(rng));
    const Vec3 p = euler_ned_frd_from_enu_flu(e);
    ASSERT_NEAR(p.x(), e.x(), 1e-9);
    ASSERT_NEAR(p.y(), -e.y(), 1e-9);
    ASSERT_NEAR(std::remainder(p.z() - (kPi / 2 - e.z()), 2 * kPi), 0.0, 1e-9);
    const Vec3 back = euler_enu_flu_from_ned_frd(p);
    ASSERT_NEAR(back.x(), e.x(), 1e-9);
    ASSERT_NEAR(back.y(), e.y(), 1e-9);
    ASSERT_NEAR(std::remainder(back.z() - e.z(), 2 * kPi), 0.0, 1e-9);
    ASSERT_NEAR(yaw_ned_from_enu(e.z()), p.z(), 1e-9);
  }
}

TEST(FrameConversion, MavlinkQuaternionOrderIsWxyz) {
  const Quat q = quat_from_wxyz({0.5f, -0.5f, 0.25f, 0.75f});
  EXPECT_EQ(q.w(), 0.5);
  EXPECT_EQ(q.x(), -0.5);
  EXPECT_EQ(q.y(), 0.25);
  EXPECT_EQ(q.z(), 0.75);
  EXPECT_EQ(wxyz_from_quat(q), (std::array<float, 4>{0.5f, -0.5f, 0.25f, 0.75f}));
}

}  // namespace
}  // namespace supertwist::mavlink
