// The STO (7)-(8) against the exact body-z dynamics (4): a true vehicle velocity is integrated
// finely (RK4, 0.1 ms) from (1b) with a manoeuvring attitude, lift and drag and a known f_loss,
// while the observer runs at 200 Hz on the sampled measurements and the zero-order-held thrust.
#include "supertwist/control/thrust_loss_observer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "supertwist/math/rotation.hpp"

namespace supertwist::control {
namespace {

constexpr Scalar kDt = 0.005;  // 200 Hz, the paper's rate

// A smooth manoeuvre: rolling, pitching and yawing. The "pilot" sets the thrust from the state:
// weight, lift, drag and loss balanced, vertical speed damped, a 5 % oscillation on top (speeds
// up to about 1.7 m/s, so lift reaches 3 N). The observer only ever sees the commanded thrust.
struct Manoeuvre {
  Scalar amplitude = 0.5;  // 0 gives a level hover; 0.5 reaches 0.8 m/s, 1.0 reaches 1.65 m/s
  Vec3 euler(Scalar t) const {
    return amplitude * Vec3(0.1 * std::sin(2.0 * t), 0.1 * std::sin(1.5 * t), 0.3 * t);
  }
  Vec3 euler_rate(Scalar t) const {
    return amplitude * Vec3(0.2 * std::cos(2.0 * t), 0.15 * std::cos(1.5 * t), 0.3);
  }
  Vec3 omega_B(Scalar t) const { return math::euler_rate_matrix(euler(t)) * euler_rate(t); }
  Scalar thrust(Scalar t, const Vec3& v, Scalar loss, const VehicleModel& m) const {
    const Mat3 R = math::rotation_from_euler(euler(t));
    const Scalar vertical =
        m.mass_kg * (m.gravity - 2.0 * v.z()) + math::aero_force_W(v, m.aero).z();
    return (vertical / R(2, 2) + loss) * (1.0 + 0.05 * std::sin(0.7 * t));
  }
};

struct ObserverRun {
  Scalar convergence_time = std::numeric_limits<Scalar>::infinity();  // |e_f| <= tol from here on
  Scalar max_err_after = 0.0;  // max |f_loss - f̂| after convergence_time + 1 s
  Scalar max_abs_estimate = 0.0;
  Scalar max_speed = 0.0;
};

// Integrates (1b) for the true velocity and runs the observer; tol is the band of |e_f| [N].
ObserverRun run_observer(const std::function<Scalar(Scalar)>& f_loss, const Manoeuvre& m,
                         Scalar horizon, Scalar tol, const VehicleModel& truth = {},
                         const VehicleModel& model = {}) {
  ThrustLossObserver obs(model);
  const Scalar M = truth.mass_kg;
  const int substeps = 50;  // 0.1 ms truth steps
  const Scalar h = kDt / substeps;
  Vec3 v(0.0, 0.0, 0.0);
  auto accel = [&](Scalar t, const Vec3& vel, Scalar f_th) {
    const Mat3 R = math::rotation_from_euler(m.euler(t));
    const Vec3 thrust_B(0.0, 0.0, f_th - f_loss(t));
    return Vec3((R * thrust_B - math::aero_force_W(vel, truth.aero)) / M -
                Vec3(0.0, 0.0, truth.gravity));
  };
  ObserverRun r;
  Scalar f_th_prev = 0.0;
  Scalar last_outside = 0.0;
  const int steps = static_cast<int>(horizon / kDt);
  std::vector<Scalar> err(static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    const Scalar t = k * kDt;
    const ObserverInput in{v, m.euler(t), m.omega_B(t), f_th_prev};
    if (!obs.update(in, kDt)) {
      ADD_FAILURE() << "observer rejected a finite input at t = " << t << ", v = " << v.transpose();
      return r;
    }
    const Scalar e_f = f_loss(t) - obs.output().f_loss_hat_N;
    err[static_cast<std::size_t>(k)] = e_f;
    if (std::abs(e_f) > tol) last_outside = t + kDt;
    r.max_abs_estimate = std::max(r.max_abs_estimate, std::abs(obs.output().f_loss_hat_N));
    r.max_speed = std::max(r.max_speed, v.norm());
    // The thrust commanded now is held over [t, t + dt], as a real autopilot does.
    const Scalar f_th = m.thrust(t, v, f_loss(t), truth);
    for (int j = 0; j < substeps; ++j) {  // RK4 of the true translational dynamics (1b)
      const Scalar tj = t + j * h;
      const Vec3 k1 = accel(tj, v, f_th);
      const Vec3 k2 = accel(tj + h / 2, v + h / 2 * k1, f_th);
      const Vec3 k3 = accel(tj + h / 2, v + h / 2 * k2, f_th);
      const Vec3 k4 = accel(tj + h, v + h * k3, f_th);
      v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    f_th_prev = f_th;
  }
  r.convergence_time = last_outside < horizon - 1.0 ? last_outside : r.convergence_time;
  for (int k = 0; k < steps; ++k) {
    if (k * kDt >= last_outside + 1.0) {
      r.max_err_after = std::max(r.max_err_after, std::abs(err[static_cast<std::size_t>(k)]));
    }
  }
  return r;
}

const Scalar kLoss = 0.80 * 1.0;  // the paper's additive fault: M * 1.0 m/s^2 [N]

TEST(ThrustLossObserver, RecoversConstantLossWithinOnePercent) {
  const ObserverRun r = run_observer([](Scalar) { return kLoss; }, Manoeuvre{}, 20.0, 0.01 * kLoss);
  // Measured: within 1 % (8 mN) from 1.36 s on, max error afterwards 5.9 mN; v1 climbs at
  // beta = 0.825 N/s towards 0.8 N, so about 1 s is the floor.
  EXPECT_LT(r.convergence_time, 1.6);
  EXPECT_LE(r.max_err_after, 0.01 * kLoss);
}

TEST(ThrustLossObserver, RecoversRampLossWithinOnePercent) {
  // Ramp at 0.5 N/s (< f̄1 = 0.75 N/s), tracked within 1 % of the final 0.8 N from the start
  // (measured: convergence time 0 s, max error 6.7 mN).
  auto ramp = [](Scalar t) { return std::min(0.5 * t, kLoss); };
  const ObserverRun r = run_observer(ramp, Manoeuvre{}, 20.0, 0.01 * kLoss);
  EXPECT_LT(r.convergence_time, 0.5);
  EXPECT_LE(r.max_err_after, 0.01 * kLoss);
}

TEST(ThrustLossObserver, RecoversSinusoidalLossWithinOnePercent) {
  // f_loss = 0.4 + 0.4 sin(1.5 t): |df/dt| = 0.6 N/s <= f̄1 = 0.75 N/s.
  auto sine = [](Scalar t) { return 0.4 + 0.4 * std::sin(1.5 * t); };
  // Measured: within 1 % of 0.8 N from 1.17 s on, max error afterwards 7.1 mN.
  const ObserverRun r = run_observer(sine, Manoeuvre{}, 30.0, 0.01 * kLoss);
  EXPECT_LT(r.convergence_time, 1.5);
  EXPECT_LE(r.max_err_after, 0.01 * kLoss);
}

TEST(ThrustLossObserver, DoesNotMistakeLiftAndDragForAFault) {
  // The harder manoeuvre: speeds up to 1.65 m/s, so lift C_L |v|^2 reaches 3.3 N (40 % of the
  // weight). The estimate stays within 20 mN of zero (measured 16 mN: explicit Euler holds the
  // fast-changing lift term constant over each 5 ms step, an O(dt) residue).
  Manoeuvre hard;
  hard.amplitude = 1.0;
  const ObserverRun r = run_observer([](Scalar) { return 0.0; }, hard, 20.0, 0.01 * kLoss);
  ASSERT_GT(r.max_speed, 1.5);
  EXPECT_LT(r.max_abs_estimate, 0.020);
  // Control case (Remark 5): an observer that ignores lift reads it as a thrust loss.
  VehicleModel no_lift;
  no_lift.aero.c_lift = 0.0;
  const ObserverRun wrong =
      run_observer([](Scalar) { return 0.0; }, hard, 20.0, 0.01 * kLoss, {}, no_lift);
  EXPECT_GT(wrong.max_abs_estimate, 1.0);
}

TEST(ThrustLossObserver, FirstStepInitialisesWithZeroInnovation) {
  ThrustLossObserver obs;
  ObserverInput in;
  in.v_W = Vec3(0.3, -0.2, 0.5);
  in.f_th_N = 7.848;
  ASSERT_TRUE(obs.update(in, kDt));
  EXPECT_DOUBLE_EQ(obs.output().e_v_Ns, 0.0);
  EXPECT_DOUBLE_EQ(obs.output().f_loss_hat_N, 0.0);
  EXPECT_DOUBLE_EQ(obs.output().v_hat_z, 0.5);
}

TEST(ThrustLossObserver, OneStepFollowsTheDocumentedEulerOrder) {
  // Level hover, v = 0: a_known = -g. With f_th = M g - 0.4 N applied for one step and the
  // measurement still 0, v̂_1 = dt * (-g + (M g - 0.4)/M) = -0.4 dt / M, e_v = M v̂ = -0.4 dt.
  const VehicleModel model;
  ThrustLossObserver obs(model);
  ObserverInput in;
  in.f_th_N = model.mass_kg * model.gravity - 0.4;
  ASSERT_TRUE(obs.update(in, kDt));
  ASSERT_TRUE(obs.update(in, kDt));
  const Scalar e_v = -0.4 * kDt;
  EXPECT_NEAR(obs.output().e_v_Ns, e_v, 1e-12);
  // v1 integrated sign(e_v,0) = sign(0) = 0 during the first propagation.
  EXPECT_NEAR(obs.output().v1_N, 0.0, 1e-15);
  EXPECT_NEAR(obs.output().f_loss_hat_N, 1.30 * -std::sqrt(0.4 * kDt), 1e-12);
  ASSERT_TRUE(obs.update(in, kDt));
  EXPECT_NEAR(obs.output().v1_N, -0.825 * kDt, 1e-15);  // beta dt sign(e_v,1)
}

TEST(ThrustLossObserver, RejectsNonFiniteInputAndKeepsItsEstimate) {
  ThrustLossObserver obs;
  ObserverInput in;
  in.f_th_N = 7.0;
  ASSERT_TRUE(obs.update(in, kDt));
  ASSERT_TRUE(obs.update(in, kDt));
  const ObserverOutput before = obs.output();
  ObserverInput bad = in;
  bad.v_W.z() = std::numeric_limits<Scalar>::quiet_NaN();
  EXPECT_FALSE(obs.update(bad, kDt));
  bad = in;
  bad.f_th_N = std::numeric_limits<Scalar>::infinity();
  EXPECT_FALSE(obs.update(bad, kDt));
  EXPECT_FALSE(obs.update(in, 0.0));
  EXPECT_FALSE(obs.update(in, -kDt));
  EXPECT_EQ(obs.output().f_loss_hat_N, before.f_loss_hat_N);
  EXPECT_EQ(obs.output().e_v_Ns, before.e_v_Ns);
}

TEST(ThrustLossObserver, IntegratorIsBoundedByTheHoverWeight) {
  // Held down (e.g. tethered) while three times the weight is commanded: the apparent "loss" of
  // 2 M g exceeds the bound, e_v stays positive forever, and v1 must stop at +M g instead of
  // winding up without bound.
  ThrustLossObserver obs;
  ObserverInput in;
  in.f_th_N = 3.0 * 0.80 * kGravity;
  for (int k = 0; k < 20000; ++k) ASSERT_TRUE(obs.update(in, kDt));
  EXPECT_GT(obs.output().e_v_Ns, 0.0);
  EXPECT_NEAR(obs.output().v1_N, 0.80 * kGravity, 1e-9);
}

TEST(ThrustLossObserver, RemarkOneGainsFromTheFaultRateBound) {
  const ObserverParams p = ObserverParams::from_fault_rate_bound(0.75);
  EXPECT_NEAR(p.alpha, 1.299, 1e-3);  // the paper's alpha = 1.30
  EXPECT_DOUBLE_EQ(p.beta, 0.825);    // the paper's beta
  EXPECT_THROW(ObserverParams::from_fault_rate_bound(0.0), std::invalid_argument);
}

TEST(ThrustLossObserver, ValidatesParametersNamingTheField) {
  ObserverParams p;
  p.beta = -1.0;
  try {
    ThrustLossObserver obs({}, p);
    FAIL() << "negative beta accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("observer.beta: -1 is out of range"), std::string::npos)
        << e.what();
  }
  VehicleModel m;
  m.mass_kg = 0.0;
  EXPECT_THROW(ThrustLossObserver(m, {}), std::invalid_argument);
}

}  // namespace
}  // namespace supertwist::control
