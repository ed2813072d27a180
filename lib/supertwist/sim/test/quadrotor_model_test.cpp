#include "supertwist/sim/quadrotor_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "supertwist/math/rotation.hpp"
#include "supertwist/sim/rk4.hpp"

namespace supertwist::sim {
namespace {

VehicleParams vacuum_no_gravity() {
  VehicleParams p;
  p.aero.c_lift = 0.0;
  p.aero.c_drag = 0.0;
  p.gravity = 0.0;
  return p;
}

// The simulator's step (QuadrotorModel::step): every analytic figure below holds for it.
void integrate(const QuadrotorModel& m, State& x, const PlantInput& u, Scalar h, int steps) {
  const QuadrotorModel::StepCoefficients c = m.step_coefficients(h);
  for (int k = 0; k < steps; ++k) m.step(x, u, c);
}

// The generic integrator on the whole right-hand side (rk4.hpp on derivative()).
void integrate_generic(const QuadrotorModel& m, State& x, const PlantInput& u, Scalar h,
                       int steps) {
  for (int k = 0; k < steps; ++k) {
    rk4_step(m, x, u, h);
    QuadrotorModel::normalize(x);
  }
}

TEST(QuadrotorModel, FreeFallFromRestMatchesHalfGTSquared) {
  VehicleParams p;
  p.aero.c_lift = 0.0;
  p.aero.c_drag = 0.0;
  const QuadrotorModel m(p);
  State x =
      make_state({0.3, -0.2, 10.0}, Vec3::Zero(), {0.1, -0.2, 0.3}, Vec3::Zero(), Vec4::Zero());
  integrate(m, x, PlantInput{}, 1e-3, 1000);  // 1 s, motors off
  const Scalar t = 1.0;
  EXPECT_NEAR(x(kPos + 2), 10.0 - 0.5 * kGravity * t * t, 1e-10);
  EXPECT_NEAR(x(kVel + 2), -kGravity * t, 1e-10);
  EXPECT_NEAR(x(kPos), 0.3, 1e-12);
  EXPECT_NEAR(x(kPos + 1), -0.2, 1e-12);
}

TEST(QuadrotorModel, CoastingWithDragFollowsAnalyticSolution) {
  // dv/dt = -(C_D/M)|v| v along a fixed direction: v(t) = v0/(1 + k v0 t), s(t) = ln(1 + k v0 t)/k.
  VehicleParams p = vacuum_no_gravity();
  p.aero.c_drag = 0.04;
  const QuadrotorModel m(p);
  const Vec3 dir = Vec3(3.0, -4.0, 12.0).normalized();
  const Scalar v0 = 8.0, k = p.aero.c_drag / p.mass_kg;
  State x = make_state(Vec3::Zero(), v0 * dir, Vec3::Zero(), Vec3::Zero(), Vec4::Zero());
  integrate(m, x, PlantInput{}, 1e-3, 5000);  // 5 s
  const Scalar t = 5.0;
  const Scalar v_exact = v0 / (1.0 + k * v0 * t);
  const Scalar s_exact = std::log(1.0 + k * v0 * t) / k;
  EXPECT_NEAR(x.segment<3>(kVel).dot(dir), v_exact, 1e-10);
  EXPECT_NEAR(x.segment<3>(kPos).dot(dir), s_exact, 1e-10);
  EXPECT_NEAR((x.segment<3>(kVel) - v_exact * dir).norm(), 0.0, 1e-10);
}

TEST(QuadrotorModel, LiftIsSubtractedAlongInertialZ) {
  VehicleParams p = vacuum_no_gravity();
  p.aero.c_lift = 1.2;
  const QuadrotorModel m(p);
  const State x =
      make_state(Vec3::Zero(), {1.0, 2.0, 0.0}, {0.3, 0.2, 0.1}, Vec3::Zero(), Vec4::Zero());
  State dx;
  m.derivative(x, PlantInput{}, dx);
  EXPECT_NEAR(dx(kVel + 2), -1.2 * 5.0 / 0.8, 1e-12);
  EXPECT_NEAR(dx(kVel), 0.0, 1e-15);
}

TEST(QuadrotorModel, ThrustActsAlongBodyZOfEquation2a) {
  const VehicleParams p = vacuum_no_gravity();
  const QuadrotorModel m(p);
  const Vec3 eul(0.2, -0.3, 1.0);
  const State x = make_state(Vec3::Zero(), Vec3::Zero(), eul, Vec3::Zero(), Vec4::Constant(2.0));
  State dx;
  m.derivative(x, PlantInput{Vec4::Constant(2.0), Vec4::Ones()}, dx);
  const Vec3 expected = math::rotation_from_euler(eul).col(2) * 8.0 / 0.8;
  EXPECT_NEAR((dx.segment<3>(kVel) - expected).norm(), 0.0, 1e-12);
  EXPECT_NEAR(dx.segment<3>(kOmega).norm(), 0.0, 1e-12);  // equal thrusts: no torque
}

TEST(QuadrotorModel, MotorGeometryGivesPx4QuadXTorqueSigns) {
  const QuadrotorModel m;
  Vec3 tau;
  Scalar T;
  const Scalar a = 0.125 / std::sqrt(2.0);
  m.wrench({0.0, 1.0, 1.0, 0.0}, tau, T);  // left motors (2 rear-left, 3 front-left): +roll (FLU)
  EXPECT_NEAR(tau.x(), 2.0 * a, 1e-15);
  EXPECT_NEAR(tau.y(), 0.0, 1e-15);
  m.wrench({0.0, 1.0, 0.0, 1.0}, tau, T);  // rear motors: nose down = +pitch about body y (left)
  EXPECT_NEAR(tau.y(), 2.0 * a, 1e-15);
  m.wrench({0.0, 0.0, 1.0, 1.0}, tau, T);  // CW rotors 3, 4: +yaw (z up)
  EXPECT_NEAR(tau.z(), 2.0 * 0.016, 1e-15);
  EXPECT_DOUBLE_EQ(T, 2.0);
}

TEST(QuadrotorModel, MotorsFollowFirstOrderLag) {
  const QuadrotorModel m(vacuum_no_gravity());
  State x = make_state(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Zero());
  const PlantInput u{Vec4(1.0, 2.0, 3.0, 4.0), Vec4::Ones()};
  integrate(m, x, u, 1e-3, 25);  // one time constant
  const Scalar f = 1.0 - std::exp(-1.0);
  // Solved exactly: only rounding is left (RK4 on it was 1e-7 off at h = tau/25).
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(x(kMotor + i), (i + 1.0) * f, 1e-14);
  State y = make_state(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Zero());
  integrate_generic(m, y, u, 1e-3, 25);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(y(kMotor + i), (i + 1.0) * f, 1e-7);
}

// The step with the motor lag solved in closed form and the generic RK4 on all 17 states are two
// integrators of the same ODE: over a second of tumbling, drifting flight with the motors chasing
// unequal commands they agree to RK4's own error, and both renormalise the quaternion.
TEST(QuadrotorModel, StepAgreesWithTheGenericRk4OnTheSameOde) {
  VehicleParams p;
  p.inertia_kgm2 << 2.8e-3, 1.0e-4, 0.0,  // a general inertia takes the full-matrix path
      1.0e-4, 3.6e-3, -2.0e-4,            //
      0.0, -2.0e-4, 5.0e-3;
  for (const QuadrotorModel& m : {QuadrotorModel(), QuadrotorModel(p)}) {
    const State x0 = make_state({0, 0, 1}, {1.0, -0.5, 0.3}, {0.3, -0.2, 0.5}, {2.0, -1.5, 1.0},
                                Vec4(1.6, 2.4, 2.0, 1.8));
    PlantInput u{Vec4(2.05, 1.9, 2.1, 1.95), Vec4(1.0, 0.9, 1.0, 1.0)};
    u.wind_W = Vec3(1.0, -2.0, 0.5);
    State a = x0, b = x0;
    integrate(m, a, u, 1e-3, 400);
    integrate_generic(m, b, u, 1e-3, 400);
    EXPECT_LT((a - b).norm(), 1e-8) << (a - b).transpose();
    EXPECT_GT((a - x0).norm(), 0.5);  // it did move
    EXPECT_NEAR(a.segment<4>(kQuat).norm(), 1.0, 1e-15);
  }
}

TEST(QuadrotorModel, TorqueFreeRotationConservesAngularMomentumAndEnergy) {
  VehicleParams p = vacuum_no_gravity();
  p.inertia_kgm2 << 2.8e-3, 1.0e-4, 0.0,  //
      1.0e-4, 3.6e-3, -2.0e-4,            //
      0.0, -2.0e-4, 5.0e-3;
  const QuadrotorModel m(p);
  State x = make_state(Vec3::Zero(), Vec3::Zero(), {0.1, 0.2, 0.3}, {1.5, -1.0, 2.0}, Vec4::Zero());
  const Mat3& J = p.inertia_kgm2;
  auto momentum = [&](const State& s) {
    const Quat q(s(kQuat), s(kQuat + 1), s(kQuat + 2), s(kQuat + 3));
    return Vec3(q.toRotationMatrix() * (J * s.segment<3>(kOmega)));
  };
  auto energy = [&](const State& s) {
    const Vec3 w = s.segment<3>(kOmega);
    return 0.5 * w.dot(J * w);
  };
  const Vec3 H0 = momentum(x);
  const Scalar E0 = energy(x);
  integrate(m, x, PlantInput{}, 1e-3, 10000);  // 10 s
  EXPECT_LT((momentum(x) - H0).norm() / H0.norm(), 1e-9);
  EXPECT_LT(std::abs(energy(x) - E0) / E0, 1e-9);
  // it did rotate (non-trivial motion about a non-principal axis)
  EXPECT_GT((x.segment<3>(kOmega) - Vec3(1.5, -1.0, 2.0)).norm(), 0.1);
}

TEST(QuadrotorModel, Rk4ErrorFallsAboutSixteenfoldWhenStepHalves) {
  const QuadrotorModel m;  // full model: gravity, lift, drag, motors, gyroscopic term
  const State x0 = make_state({0, 0, 1}, {1.0, -0.5, 0.3}, {0.3, -0.2, 0.5}, {2.0, -1.5, 1.0},
                              Vec4(1.6, 2.4, 2.0, 1.8));
  const PlantInput u{Vec4(2.05, 1.9, 2.1, 1.95), Vec4::Ones()};
  // (The paper's lift C_L |v|^2 is subtracted along -z: with large speeds dv_z/dt = -1.5 v^2 blows
  // up in finite time once the vehicle falls faster than ~2.5 m/s, so the case is kept short.)
  const Scalar T = 0.4, h = 0.004;
  auto solve = [&](Scalar step) {
    State x = x0;
    integrate(m, x, u, step, static_cast<int>(std::lround(T / step)));
    return x;
  };
  const State ref = solve(h / 64.0);
  const Scalar e1 = (solve(h) - ref).norm();
  const Scalar e2 = (solve(h / 2.0) - ref).norm();
  const Scalar e4 = (solve(h / 4.0) - ref).norm();
  RecordProperty("rk4_ratio_h_h2", std::to_string(e1 / e2));
  RecordProperty("rk4_ratio_h2_h4", std::to_string(e2 / e4));
  std::printf("RK4 error h=%.4f: %.3e, h/2: %.3e, h/4: %.3e, ratios %.2f %.2f\n", h, e1, e2, e4,
              e1 / e2, e2 / e4);
  EXPECT_GT(e1 / e2, 12.0);
  EXPECT_LT(e1 / e2, 20.0);
  EXPECT_GT(e2 / e4, 12.0);
  EXPECT_LT(e2 / e4, 20.0);
}

TEST(QuadrotorModel, InvalidParamsThrowNamingTheField) {
  VehicleParams p;
  p.mass_kg = -1.0;
  try {
    QuadrotorModel m(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle.mass: "), std::string::npos);
  }
  VehicleParams q;
  q.inertia_kgm2(0, 1) = 1e-3;  // asymmetric
  EXPECT_THROW(QuadrotorModel{q}, std::invalid_argument);
  VehicleParams r;
  r.thrust_model_factor = 1.5;
  EXPECT_THROW(QuadrotorModel{r}, std::invalid_argument);
}

TEST(ThrustCurve, InverseIsExactAndDefaultHoverThrustIsTheNormalizerDefault) {
  for (Scalar f : {0.0, 0.3, 1.0}) {
    for (Scalar t = 0.0; t <= 1.0; t += 0.05) {
      EXPECT_NEAR(thrust_curve(inverse_thrust_curve(t, f), f), t, 1e-14);
    }
  }
  EXPECT_DOUBLE_EQ(thrust_curve(1.0, 0.3), 1.0);
  EXPECT_NEAR(VehicleParams{}.hover_thrust(), 0.80 * 9.81 / 28.0, 1e-15);
}

}  // namespace
}  // namespace supertwist::sim
