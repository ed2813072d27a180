// design: adaptive of the thrust-loss observer (thrust_loss_observer.hpp), each part against an
// exact answer: the implicit step against its closed form worked by hand, the lag- and
// latency-aware prediction on a plant that has exactly that lag and delay, the gains bounded and
// back at rest in the steady state, no chattering of e_v on the sliding set, the refinement
// exact on a constant loss and on a ramp, and faster and quieter than the pair alone in noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "supertwist/control/thrust_loss_observer.hpp"

namespace supertwist::control {
namespace {

constexpr Scalar kDt = 0.005;  // 200 Hz
constexpr Scalar kMass = 0.8;
constexpr Scalar kG = 9.81;

/// No lift, no drag: in a level hover (no rates) the body-z dynamics are exactly
/// dv/dt = -g + (f_act - f_loss)/M, so a plant can be integrated in closed form.
VehicleModel level_model() {
  VehicleModel m;
  m.mass_kg = kMass;
  m.gravity = kG;
  m.aero.c_lift = 0.0;
  m.aero.c_drag = 0.0;
  return m;
}

/// The parts of design adaptive, each on or off (the refinement E off unless asked: the tests of
/// the other parts look at the pair's v1).
ObserverParams adaptive(bool gains, bool implicit, bool lag, bool aligned, bool refine = false) {
  ObserverParams p;
  p.design = ObserverDesign::kAdaptive;
  p.adaptive.adaptive_gains = gains;
  p.adaptive.implicit = implicit;
  p.adaptive.motor_lag = lag;
  p.adaptive.latency_aligned = aligned;
  p.adaptive.refine = refine;
  return p;
}

ObserverInput level(Scalar v_z, Scalar f_th, Scalar age = 0.0, bool fresh = true) {
  ObserverInput in;
  in.v_W = Vec3(0.0, 0.0, v_z);
  in.f_th_N = f_th;
  in.sample_age_s = age;
  in.fresh = fresh;
  return in;
}

/// A level-hover plant, stepped exactly at the controller rate: the commanded thrust goes
/// through a first-order motor lag (tau; 0: none), the measurement is `delay_steps` old and a
/// fresh sample arrives only every `hold_steps` steps (held in between, as 120 Hz mocap is).
struct LevelPlant {
  Scalar tau = 0.0;
  int delay_steps = 0;
  int hold_steps = 1;
  Scalar v = 0.0;            // true body-z velocity
  Scalar f_act = 0.0;        // thrust the motors make
  std::vector<Scalar> past;  // true velocity at each step
  int k = 0;

  /// The measurement of step k (before step()).
  [[nodiscard]] ObserverInput measure(Scalar f_th_last) const {
    const int sampled_at = ((k - delay_steps) / hold_steps) * hold_steps;  // last sample taken
    const int taken = std::max(sampled_at, 0);
    const bool fresh = k == 0 || (k - delay_steps) % hold_steps == 0;
    const Scalar age = (k - taken) * kDt;
    return level(past.empty() ? v : past[static_cast<std::size_t>(taken)], f_th_last, age, fresh);
  }
  void record() { past.push_back(v); }
  /// Holds f_th over one step with the constant loss.
  void step(Scalar f_th, Scalar loss) {
    if (tau > 0.0) {
      const Scalar d = std::exp(-kDt / tau);
      const Scalar integral = kDt * f_th + (f_act - f_th) * tau * (1.0 - d);
      v += -kG * kDt + (integral - kDt * loss) / kMass;
      f_act = f_th + (f_act - f_th) * d;
    } else {
      v += -kG * kDt + (f_th - loss) / kMass * kDt;
      f_act = f_th;
    }
    ++k;
  }
};

TEST(AdaptiveObserver, ImplicitStepIsTheClosedFormWorkedByHand) {
  // Fixed gains (alpha 1.3, beta 0.825), no lag, no alignment: step 1 predicts v̂⁻ = 0 exactly
  // (hover thrust, no loss), so the innovation is p = M (0 - y).
  const Scalar alpha = 1.3, beta = 0.825, h = kDt;
  const Scalar h2b = h * h * beta;  // 2.0625e-5 N s
  {
    ThrustLossObserver obs(level_model(), adaptive(false, true, false, false));
    ASSERT_TRUE(obs.update(level(0.0, kMass * kG), h));
    const Scalar y = -0.01;
    const Scalar p = kMass * (0.0 - y);  // 0.008 N s > h^2 beta
    ASSERT_TRUE(obs.update(level(y, kMass * kG), h));
    const Scalar root = 0.5 * (-h * alpha + std::sqrt(h * h * alpha * alpha + 4.0 * (p - h2b)));
    const Scalar e = root * root;
    // e + h alpha sig(e) + h^2 beta = p: the implicit equation holds.
    EXPECT_NEAR(e + h * alpha * std::sqrt(e) + h2b, p, 1e-15);
    EXPECT_NEAR(obs.output().e_v_Ns, e, 1e-15);
    EXPECT_NEAR(obs.output().v1_N, h * beta, 1e-15);  // s = sign(p) = 1
    EXPECT_NEAR(obs.output().f_loss_hat_N, h * beta, 1e-15);
    EXPECT_NEAR(obs.output().v_hat_z, y + e / kMass, 1e-15);
  }
  {
    // |p| <= h^2 beta: on the sliding set, e = 0 and v1 takes exactly p/h.
    ThrustLossObserver obs(level_model(), adaptive(false, true, false, false));
    ASSERT_TRUE(obs.update(level(0.0, kMass * kG), h));
    const Scalar y = -1e-5;
    const Scalar p = kMass * (0.0 - y);  // 8e-6 N s
    ASSERT_LT(p, h2b);
    ASSERT_TRUE(obs.update(level(y, kMass * kG), h));
    EXPECT_EQ(obs.output().e_v_Ns, 0.0);
    EXPECT_NEAR(obs.output().v1_N, p / h, 1e-15);
    EXPECT_NEAR(obs.output().v_hat_z, y, 1e-18);
  }
}

/// Flies the plant with a constant loss and a thrust with a slow wobble; returns e_v per step.
std::vector<Scalar> fly(ThrustLossObserver& obs, LevelPlant& plant, Scalar loss, int steps,
                        std::vector<Scalar>* v1 = nullptr, std::vector<Scalar>* gains = nullptr,
                        std::vector<Scalar>* f_hat = nullptr) {
  std::vector<Scalar> e;
  Scalar f_last = kMass * kG + loss;
  plant.f_act = f_last;
  for (int k = 0; k < steps; ++k) {
    plant.record();
    EXPECT_TRUE(obs.update(plant.measure(f_last), kDt));
    e.push_back(obs.output().e_v_Ns);
    if (v1 != nullptr) v1->push_back(obs.output().v1_N);
    if (gains != nullptr) gains->push_back(obs.output().gain_L);
    if (f_hat != nullptr) f_hat->push_back(obs.output().f_loss_hat_N);
    const Scalar f_th = kMass * kG + loss + 0.5 * std::sin(3.0 * k * kDt);
    plant.step(f_th, loss);
    f_last = f_th;
  }
  return e;
}

TEST(AdaptiveObserver, ImplicitStepDoesNotChatterOnTheSlidingSet) {
  // Noise-free, exact model: after convergence the implicit scheme sits on e = 0 exactly, v1 on
  // the loss; explicit Euler of the same pair keeps switching sign(e) and v1 by h beta.
  const Scalar loss = 0.8;
  const int steps = 3000;  // 15 s; the last 5 s are judged
  auto judge = [&](bool implicit, int& sign_changes, Scalar& max_e, Scalar& max_v1_err) {
    ThrustLossObserver obs(level_model(), adaptive(false, implicit, false, false));
    LevelPlant plant;
    std::vector<Scalar> v1;
    const std::vector<Scalar> e = fly(obs, plant, loss, steps, &v1);
    sign_changes = 0;
    max_e = max_v1_err = 0.0;
    for (int k = 2000; k < steps; ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (e[i] * e[i - 1] < 0.0) ++sign_changes;
      max_e = std::max(max_e, std::abs(e[i]));
      max_v1_err = std::max(max_v1_err, std::abs(v1[i] - loss));
    }
  };
  int implicit_changes = 0, explicit_changes = 0;
  Scalar implicit_e = 0, explicit_e = 0, implicit_v1 = 0, explicit_v1 = 0;
  judge(true, implicit_changes, implicit_e, implicit_v1);
  judge(false, explicit_changes, explicit_e, explicit_v1);
  EXPECT_EQ(implicit_changes, 0);
  EXPECT_EQ(implicit_e, 0.0);
  EXPECT_LT(implicit_v1, 1e-9);
  EXPECT_GT(explicit_changes, 300);  // about every other step
  EXPECT_GT(explicit_v1, 1e-3);      // v1 chatters by h beta = 4 mN
}

TEST(AdaptiveObserver, LagAndLatencyAwarePredictionIsExactOnSuchAPlant) {
  // Motors with a 25 ms lag, a 10 ms (2-step) delay, a fresh sample every other step; no loss.
  // With both parts on, the prediction of the sample's instant is the sample: e_v = 0 at every
  // step and v1 stays 0. Without either part, the lag or the delay looks like a loss.
  auto worst = [](bool lag, bool aligned, Scalar& max_e, Scalar& max_v1) {
    ObserverParams p = adaptive(false, true, lag, aligned);
    p.adaptive.motor_time_constant_s = 0.025;
    ThrustLossObserver obs(level_model(), p);
    LevelPlant plant;
    plant.tau = 0.025;
    plant.delay_steps = 2;
    plant.hold_steps = 2;
    std::vector<Scalar> v1;
    const std::vector<Scalar> e = fly(obs, plant, 0.0, 2000, &v1);
    max_e = max_v1 = 0.0;
    for (std::size_t i = 0; i < e.size(); ++i) {
      max_e = std::max(max_e, std::abs(e[i]));
      max_v1 = std::max(max_v1, std::abs(v1[i]));
    }
  };
  Scalar e_all = 0, v1_all = 0, e_nolag = 0, v1_nolag = 0, e_nodelay = 0, v1_nodelay = 0;
  worst(true, true, e_all, v1_all);
  worst(false, true, e_nolag, v1_nolag);
  worst(true, false, e_nodelay, v1_nodelay);
  EXPECT_LT(e_all, 1e-12);
  EXPECT_LT(v1_all, 1e-9);
  EXPECT_GT(v1_nolag, 1e-2);    // the lag of a 0.5 N wobble seen as a loss
  EXPECT_GT(v1_nodelay, 1e-2);  // so is the delay
}

TEST(AdaptiveObserver, GainsAreBoundedRiseAfterALossAndShrinkBackInTheSteadyState) {
  for (const Scalar gain_max : {80.0, 5.0}) {
    ObserverParams p = adaptive(true, true, false, false);
    p.adaptive.gain_max = gain_max;
    ThrustLossObserver obs(level_model(), p);
    LevelPlant plant;
    std::vector<Scalar> v1, gains;
    // 2 N from the start against an estimate of 0: the gains must rise.
    fly(obs, plant, 2.0, 4000, &v1, &gains);
    Scalar peak = 0.0;
    for (const Scalar L : gains) {
      EXPECT_GE(L, p.adaptive.gain_min);
      EXPECT_LE(L, gain_max);
      peak = std::max(peak, L);
    }
    EXPECT_GT(peak, std::min(gain_max, 10.0 * p.adaptive.gain_min)) << gain_max;
    EXPECT_NEAR(gains.back(), p.adaptive.gain_min, 1e-9) << gain_max;  // at rest again
    EXPECT_NEAR(v1.back(), 2.0, 1e-6) << gain_max;
  }
}

TEST(AdaptiveObserver, FasterThanThePapersGainsAfterALargeLoss) {
  // 2 N from the start: v1 within 5 % of it after how long, paper vs adaptive (both noise-free).
  auto time_to_5_percent = [](const ObserverParams& p) {
    ThrustLossObserver obs(level_model(), p);
    LevelPlant plant;
    std::vector<Scalar> f_hat;
    fly(obs, plant, 2.0, 2000, nullptr, nullptr, &f_hat);
    for (std::size_t i = f_hat.size(); i-- > 0;) {
      if (std::abs(f_hat[i] - 2.0) > 0.1) return static_cast<Scalar>(i + 1) * kDt;
    }
    return 0.0;
  };
  const Scalar paper = time_to_5_percent(ObserverParams{});
  const Scalar pair = time_to_5_percent(adaptive(true, true, true, true, false));
  const Scalar adapt = time_to_5_percent(adaptive(true, true, true, true, true));
  EXPECT_GT(paper, 2.0);  // beta = 0.825 N/s: 2.3 s at least
  EXPECT_LT(pair, 0.3);
  EXPECT_LT(adapt, 0.3);
}

/// Flies the level plant with loss(t) (no lag, no delay) and the measurement's velocity plus
/// white noise of sigma [m/s] (fixed seed); returns f̂ per step (and v1 if asked).
template <class Loss>
std::vector<Scalar> fly_loss(ThrustLossObserver& obs, Loss loss, int steps, Scalar sigma,
                             std::vector<Scalar>* v1 = nullptr) {
  LevelPlant plant;
  std::mt19937_64 rng(7);
  std::normal_distribution<Scalar> noise(0.0, 1.0);
  std::vector<Scalar> f_hat;
  Scalar f_last = kMass * kG;
  plant.f_act = f_last;
  for (int k = 0; k < steps; ++k) {
    plant.record();
    ObserverInput in = plant.measure(f_last);
    in.v_W.z() += sigma * noise(rng);
    EXPECT_TRUE(obs.update(in, kDt));
    f_hat.push_back(obs.output().f_loss_hat_N);
    if (v1 != nullptr) v1->push_back(obs.output().v1_N);
    const Scalar f_th = kMass * kG + 0.5 * std::sin(3.0 * k * kDt);
    plant.step(f_th, loss(k * kDt));
    f_last = f_th;
  }
  return f_hat;
}

TEST(AdaptiveObserver, RefinementIsExactOnAConstantLossAndFollowsARampWithoutLag) {
  // Noise-free: the filter's model holds exactly (a loss with a constant rate), so its estimate
  // converges to the loss itself, for a step and for a ramp of 0.2 N/s alike.
  ThrustLossObserver step(level_model(), adaptive(true, true, false, false, true));
  const std::vector<Scalar> f_step = fly_loss(
      step, [](Scalar) { return 1.5; }, 4000, 0.0);
  EXPECT_NEAR(f_step.back(), 1.5, 1e-6);
  ThrustLossObserver ramp(level_model(), adaptive(true, true, false, false, true));
  const auto loss = [](Scalar t) { return 0.3 + 0.2 * t; };
  const std::vector<Scalar> f_ramp = fly_loss(ramp, loss, 4000, 0.0);  // 20 s
  Scalar worst = 0.0;  // over the last 5 s; the loss held over step k is loss(k dt)
  for (std::size_t k = 3000; k < f_ramp.size(); ++k)
    worst = std::max(worst, std::abs(f_ramp[k] - loss(static_cast<Scalar>(k - 1) * kDt)));
  EXPECT_LT(worst, 2e-3);  // of a loss of 3.3-4.3 N
}

TEST(AdaptiveObserver, RefinementClosesAStepFasterThanThePairAloneInNoise) {
  // 1 cm/s of velocity noise, a 0.8 N step at 5 s: the time after which the 0.25 s mean of f̂
  // stays within 5 % of the loss (as the flight summary measures convergence), and the RMS error
  // of f̂ over the last 5 s, with and without E (the pair's gains adapt in both). The refinement
  // closes the step sooner; in the steady state it is the noisier of the two (its steady gains
  // are those of a loss that may move), within 5 % of the loss.
  auto judge = [](bool refine, Scalar& settle, Scalar& rms) {
    ThrustLossObserver obs(level_model(), adaptive(true, true, false, false, refine));
    const std::vector<Scalar> f = fly_loss(
        obs, [](Scalar t) { return t >= 5.0 ? 0.8 : 0.0; }, 3000, 0.01);
    settle = 0.0;
    for (std::size_t k = f.size(); k-- > 1050;) {
      Scalar mean = 0.0;
      for (std::size_t j = k - 49; j <= k; ++j) mean += f[j] / 50.0;
      if (std::abs(mean - 0.8) > 0.04) {
        settle = static_cast<Scalar>(k + 1) * kDt - 5.0;
        break;
      }
    }
    Scalar sum = 0.0;
    for (std::size_t k = 2000; k < f.size(); ++k) sum += (f[k] - 0.8) * (f[k] - 0.8);
    rms = std::sqrt(sum / 1000.0);
  };
  Scalar settle_pair = 0, rms_pair = 0, settle_refined = 0, rms_refined = 0;
  judge(false, settle_pair, rms_pair);
  judge(true, settle_refined, rms_refined);
  EXPECT_LT(settle_refined, 0.5) << settle_pair;
  EXPECT_LT(settle_refined, settle_pair);
  EXPECT_LT(rms_refined, 0.04);  // 5 % of the loss
  EXPECT_LT(rms_pair, 0.04);
  std::printf("settle: pair %.3f s, refined %.3f s; RMS: pair %.4f N, refined %.4f N\n",
              settle_pair, settle_refined, rms_pair, rms_refined);
}

TEST(AdaptiveObserver, RejectsNonFiniteInputAndABadAgeChangingNothing) {
  ThrustLossObserver obs(level_model(), adaptive(true, true, true, true, true));
  ASSERT_TRUE(obs.update(level(0.0, kMass * kG), kDt));
  ASSERT_TRUE(obs.update(level(-0.01, kMass * kG), kDt));
  const ObserverOutput before = obs.output();
  EXPECT_FALSE(obs.update(level(std::nan(""), kMass * kG), kDt));
  EXPECT_FALSE(obs.update(level(0.0, kMass * kG, -0.01), kDt));
  EXPECT_FALSE(obs.update(level(0.0, kMass * kG, std::numeric_limits<Scalar>::infinity()), kDt));
  EXPECT_FALSE(obs.update(level(0.0, kMass * kG), 0.0));
  EXPECT_EQ(obs.output().f_loss_hat_N, before.f_loss_hat_N);
  EXPECT_EQ(obs.output().e_v_Ns, before.e_v_Ns);
  EXPECT_EQ(obs.output().gain_L, before.gain_L);
  // An age older than the ring is compared with its oldest prediction, not extrapolated.
  EXPECT_TRUE(obs.update(level(0.0, kMass * kG, 10.0), kDt));
  EXPECT_TRUE(std::isfinite(obs.output().f_loss_hat_N));
}

TEST(AdaptiveObserver, AStepAllocatesNothing) {
  ThrustLossObserver obs(level_model(), adaptive(true, true, true, true, true));
  LevelPlant plant;
  plant.tau = 0.025;
  plant.delay_steps = 2;
  plant.hold_steps = 2;
  plant.past.reserve(4000);
  fly(obs, plant, 0.5, 10);
  std::vector<Scalar> e;
  e.reserve(4000);
  const test::AllocationCounter allocations;
  Scalar f_last = kMass * kG;
  for (int k = 0; k < 3000; ++k) {
    plant.record();
    obs.update(plant.measure(f_last), kDt);
    e.push_back(obs.output().e_v_Ns);
    plant.step(kMass * kG + 0.5, 0.5);
    f_last = kMass * kG + 0.5;
  }
  EXPECT_EQ(allocations.count(), 0u);
}

TEST(AdaptiveObserver, ValidatesItsTableAndTheBoundsOrder) {
  ObserverParams p = adaptive(true, true, true, true);
  p.adaptive.gain_min = 10.0;
  p.adaptive.gain_max = 5.0;
  try {
    p.validate();
    ADD_FAILURE() << "gain_max < gain_min accepted";
  } catch (const fields::FieldError& e) {
    EXPECT_EQ(e.key(), "observer.gain_max");
  }
  p.adaptive.gain_max = 50.0;
  p.adaptive.gain_drop = 1.5;
  EXPECT_THROW(p.validate(), fields::FieldError);
  p.adaptive.gain_drop = 0.7;
  p.adaptive.refine = true;
  // A trigger at or below the resting gain would declare a change at every correction.
  p.adaptive.refine_trigger = p.adaptive.gain_min;
  try {
    p.validate();
    ADD_FAILURE() << "refine_trigger <= gain_min accepted";
  } catch (const fields::FieldError& e) {
    EXPECT_EQ(e.key(), "observer.refine_trigger");
  }
  p.adaptive.refine = false;  // not used then
  EXPECT_NO_THROW(p.validate());
  // The paper's design does not look at the adaptive table.
  p.design = ObserverDesign::kPaper;
  EXPECT_NO_THROW(p.validate());
}

}  // namespace
}  // namespace supertwist::control
