#include "supertwist/math/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "supertwist/math/scalar_math.hpp"

namespace supertwist::math {
namespace {

constexpr Scalar kTol = 1e-12;

TEST(Rotation, IsOrthonormalWithUnitDeterminant) {
  for (const Vec3& e : {Vec3(0.1, -0.2, 0.3), Vec3(-1.2, 0.7, 2.9), Vec3(3.0, -1.4, -3.1)}) {
    const Mat3 R = rotation_from_euler(e);
    EXPECT_LT((R * R.transpose() - Mat3::Identity()).norm(), kTol);
    EXPECT_NEAR(R.determinant(), 1.0, kTol);
  }
}

TEST(Rotation, MatchesEquation2aAtKnownAngles) {
  // Pure yaw of 90 deg maps body x to inertial y.
  const Mat3 Rz = rotation_from_euler(Vec3(0.0, 0.0, kPi / 2));
  EXPECT_LT((Rz * Vec3::UnitX() - Vec3::UnitY()).norm(), kTol);
  // Pure pitch of 90 deg maps body z to inertial x (R(0,2) = C_psi S_theta C_phi = 1).
  const Mat3 Ry = rotation_from_euler(Vec3(0.0, kPi / 2, 0.0));
  EXPECT_LT((Ry * Vec3::UnitZ() - Vec3::UnitX()).norm(), kTol);
  // Pure roll of 90 deg maps body z to inertial -y (R(1,2) = -C_psi S_phi = -1).
  const Mat3 Rx = rotation_from_euler(Vec3(kPi / 2, 0.0, 0.0));
  EXPECT_LT((Rx * Vec3::UnitZ() + Vec3::UnitY()).norm(), kTol);

  // Every entry of (2a) written out by hand at phi = 0.3, theta = -0.4, psi = 1.1.
  const Scalar f = 0.3, t = -0.4, p = 1.1;
  const Mat3 R = rotation_from_euler(Vec3(f, t, p));
  using std::cos, std::sin;
  EXPECT_NEAR(R(0, 0), cos(p) * cos(t), kTol);
  EXPECT_NEAR(R(0, 1), cos(p) * sin(t) * sin(f) - sin(p) * cos(f), kTol);
  EXPECT_NEAR(R(0, 2), cos(p) * sin(t) * cos(f) + sin(p) * sin(f), kTol);
  EXPECT_NEAR(R(1, 0), sin(p) * cos(t), kTol);
  EXPECT_NEAR(R(1, 1), sin(p) * sin(t) * sin(f) + cos(p) * cos(f), kTol);
  EXPECT_NEAR(R(1, 2), sin(p) * sin(t) * cos(f) - cos(p) * sin(f), kTol);
  EXPECT_NEAR(R(2, 0), -sin(t), kTol);
  EXPECT_NEAR(R(2, 1), cos(t) * sin(f), kTol);
  EXPECT_NEAR(R(2, 2), cos(t) * cos(f), kTol);
  // And it is Rz(psi) Ry(theta) Rx(phi), independently built by Eigen.
  const Mat3 R_eigen = (Eigen::AngleAxisd(p, Vec3::UnitZ()) * Eigen::AngleAxisd(t, Vec3::UnitY()) *
                        Eigen::AngleAxisd(f, Vec3::UnitX()))
                           .toRotationMatrix();
  EXPECT_LT((R - R_eigen).norm(), kTol);
}

TEST(Rotation, EulerRoundTripsThroughMatrixAndQuaternion) {
  const Vec3 e(0.4, -0.9, -2.5);
  EXPECT_LT((euler_from_rotation(rotation_from_euler(e)) - e).norm(), 1e-12);
  const Quat q = quaternion_from_euler(e);
  EXPECT_NEAR(q.norm(), 1.0, kTol);
  EXPECT_LT((q.toRotationMatrix() - rotation_from_euler(e)).norm(), kTol);
  EXPECT_LT((euler_from_quaternion(q) - e).norm(), 1e-12);
}

TEST(Rotation, EulerRateMatrixMapsEulerRatesToBodyRates) {
  // Integrate dPhi/dt = R_q^{-1} omega_B with a tiny step and compare the resulting rotation
  // with the exact body-rate kinematics dR/dt = R [omega]x (finite-difference check of (1c)).
  const Vec3 e0(0.2, -0.3, 0.8);
  const Vec3 omega_B(0.7, -0.4, 1.3);
  const Scalar h = 1e-6;
  const Vec3 e_dot = euler_rate_matrix(e0).inverse() * omega_B;
  const Mat3 R_fd =
      (rotation_from_euler(e0 + h * e_dot) - rotation_from_euler(e0 - h * e_dot)) / (2 * h);
  const Mat3 R_exact = rotation_from_euler(e0) * skew(omega_B);
  EXPECT_LT((R_fd - R_exact).norm(), 1e-8);
}

TEST(Rotation, EulerRateMatrixMatchesEquation2b) {
  const Scalar f = -0.5, t = 0.25;
  const Mat3 Rq = euler_rate_matrix(Vec3(f, t, 2.0));
  Mat3 expected;
  expected << 1, 0, -std::sin(t), 0, std::cos(f), std::cos(t) * std::sin(f), 0, -std::sin(f),
      std::cos(t) * std::cos(f);
  EXPECT_LT((Rq - expected).norm(), kTol);
}

TEST(Rotation, SkewIsCrossProduct) {
  const Vec3 a(1.0, -2.0, 0.5), b(0.3, 0.7, -1.1);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), kTol);
}

}  // namespace
}  // namespace supertwist::math
