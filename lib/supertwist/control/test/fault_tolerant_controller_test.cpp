#include "supertwist/control/fault_tolerant_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "alloc_counter.hpp"
#include "supertwist/control/reference/trajectory.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {
namespace {

constexpr Scalar kDt = 0.005;

TEST(FaultTolerantController, FeedsLastStepsThrustToTheObserver) {
  FaultTolerantController ftc;
  const CircleTrajectory circle;
  Measurement y;
  y.x_W = circle.sample(0.0).position;
  ASSERT_TRUE(ftc.update(y, circle.sample(0.0), true, kDt));
  const Scalar f_th_0 = ftc.command().f_th_N;
  ASSERT_TRUE(ftc.update(y, circle.sample(kDt), true, kDt));
  // Reproduce step 2 of the observer by hand: v̂_1 = v_z^B + dt (a_known + (f_th_0 - f̂_0)/M).
  const Scalar v_hat = kDt * (-kGravity + f_th_0 / 0.8);
  EXPECT_NEAR(ftc.observer().output().v_hat_z, v_hat, 1e-12);
  EXPECT_NEAR(ftc.command().dk_hat, ftc.command().f_loss_hat_N / ftc.command().f_th_N, 1e-15);
  EXPECT_NEAR(ftc.command().thrust_norm, ftc.normalizer().normalize(ftc.command().f_th_N), 1e-15);
}

TEST(FaultTolerantController, CompensationIsTheObserversV1WhateverItsAlpha) {
  // (13a) adds f̂_loss - alpha sig(e_v) = v1: with compensation on, f_th = M f_nom + v1 exactly,
  // for any alpha of the observer (the controller has no alpha of its own to disagree with).
  for (const Scalar alpha : {0.5, 1.30, 4.0}) {
    FaultTolerantControllerParams p;
    p.observer.alpha = alpha;
    p.observer.initial_loss_N = 0.4;
    FaultTolerantController ftc(p);
    const CircleTrajectory circle;
    Measurement y;
    y.x_W = circle.sample(0.0).position;
    y.v_W = Vec3(0.0, 0.1, -0.05);
    ASSERT_TRUE(ftc.update(y, circle.sample(0.0), true, kDt));
    y.v_W.z() = 0.08;  // e_v != 0 at the second step
    ASSERT_TRUE(ftc.update(y, circle.sample(kDt), true, kDt));
    const ObserverOutput& o = ftc.observer().output();
    ASSERT_GT(std::abs(o.e_v_Ns), 1e-4) << alpha;
    EXPECT_NEAR(o.f_loss_hat_N - alpha * math::sig(o.e_v_Ns), o.v1_N, 1e-12) << alpha;
    const ControllerOutput& u = ftc.controller().output();
    EXPECT_EQ(u.f_th_N, 0.8 * u.f_nom + o.v1_N) << alpha;
  }
}

TEST(FaultTolerantController, AStepAllocatesNothing) {
  FaultTolerantController ftc;
  const CircleTrajectory circle;
  Measurement y;
  y.x_W = Vec3(1.0, 0.0, 1.4);
  y.v_W = Vec3(0.0, 0.4, 0.1);
  y.euler = Vec3(0.01, -0.02, 0.1);
  y.omega_B = Vec3(0.1, 0.0, -0.05);
  ASSERT_TRUE(ftc.update(y, circle.sample(0.0), true, kDt));
  const test::AllocationCounter allocations;
  for (int k = 1; k < 2000; ++k) {
    y.x_W.z() += 1e-4;
    ftc.update(y, circle.sample(k * kDt), k < 1000, kDt);
  }
  EXPECT_EQ(allocations.count(), 0u);
}

TEST(FaultTolerantController, NeverEmitsANonFiniteCommand) {
  // Random finite and non-finite inputs, including huge values: every command stays finite
  // and the normalised thrust stays within its limits.
  FaultTolerantController ftc;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<Scalar> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 9);
  const Scalar specials[] = {std::numeric_limits<Scalar>::quiet_NaN(),
                             std::numeric_limits<Scalar>::infinity(), -1e300, 1e300, 0.0};
  const CircleTrajectory circle;
  int rejected = 0;
  for (int k = 0; k < 20000; ++k) {
    Measurement y;
    const Scalar scale = (k % 3 == 0) ? 1e3 : 1.0;
    for (int i = 0; i < 3; ++i) {
      y.x_W(i) = scale * u(rng);
      y.v_W(i) = scale * u(rng);
      y.euler(i) = 3.0 * u(rng);
      y.omega_B(i) = scale * u(rng);
    }
    if (pick(rng) == 0) y.v_W(pick(rng) % 3) = specials[pick(rng) % 5];
    if (pick(rng) == 0) y.euler(pick(rng) % 3) = specials[pick(rng) % 5];
    if (!ftc.update(y, circle.sample(k * kDt), pick(rng) < 5, kDt)) ++rejected;
    const Command& c = ftc.command();
    ASSERT_TRUE(std::isfinite(c.f_th_N) && std::isfinite(c.thrust_norm) &&
                c.omega_d_B.allFinite() && c.euler_d.allFinite() && std::isfinite(c.f_loss_hat_N) &&
                std::isfinite(c.dk_hat))
        << "step " << k;
    ASSERT_GE(c.thrust_norm, 0.0);
    ASSERT_LE(c.thrust_norm, 1.0);
  }
  EXPECT_GT(rejected, 100);  // the non-finite inputs really were exercised
}

TEST(FaultTolerantController, ResetRestoresHover) {
  FaultTolerantController ftc;
  Measurement y;
  y.x_W = Vec3(0, 0, 0.5);
  ASSERT_TRUE(ftc.update(y, HoverTrajectory(Vec3(0, 0, 1.5)).sample(0.0), true, kDt));
  ftc.reset();
  EXPECT_NEAR(ftc.command().f_th_N, 0.8 * kGravity, 1e-12);
  EXPECT_FALSE(ftc.observer().initialized());
  EXPECT_EQ(ftc.controller().integrators(), Vec3::Zero());
}

}  // namespace
}  // namespace supertwist::control
