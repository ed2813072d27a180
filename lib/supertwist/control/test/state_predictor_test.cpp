#include "supertwist/control/state_predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "supertwist/math/rotation.hpp"

namespace supertwist::control {
namespace {

constexpr std::int64_t kMs = 1'000'000;

VehicleModel still_air() {
  VehicleModel m;
  m.aero = {0.0, 0.0};
  return m;
}

/// Commands every 5 ms from t0 for `n` periods: thrust f(k), rates w.
template <class F>
CommandHistory history_of(std::int64_t t0, int n, F f, const Vec3& w = Vec3::Zero()) {
  CommandHistory h;
  for (int k = 0; k < n; ++k) h.push({t0 + k * 5 * kMs, f(k), w});
  return h;
}

TEST(CommandHistory, FindsTheCommandInEffectAndTheNextChange) {
  CommandHistory h;
  EXPECT_EQ(h.at(0), nullptr);
  for (int k = 0; k < 600; ++k) h.push({k * 10, static_cast<Scalar>(k), Vec3::Zero()});
  EXPECT_EQ(h.size(), CommandHistory::kCapacity);
  EXPECT_EQ(h.at(5995)->f_th_N, 599.0);
  EXPECT_EQ(h.at(1234)->f_th_N, 123.0);
  EXPECT_EQ(h.at(0)->f_th_N, 88.0) << "older than the history: the oldest kept";
  EXPECT_EQ(h.next_after(1234), 1240);
  EXPECT_EQ(h.next_after(5990), std::numeric_limits<std::int64_t>::max());
  h.push({10, 1.0, Vec3::Zero()});  // back in time: ignored
  EXPECT_EQ(h.at(6000)->f_th_N, 599.0);
}

TEST(StatePredictor, AHoverStaysWhereItIs) {
  const VehicleModel m = still_air();
  const Scalar hover = m.mass_kg * m.gravity;
  const CommandHistory h = history_of(0, 100, [&](int) { return hover; });
  PredictionRequest r;
  r.sample.x_W = Vec3(1, 2, 3);
  r.sample_ns = 200 * kMs;
  r.until_ns = 320 * kMs;
  r.command_delay_ns = 10 * kMs;
  const Measurement p = predict_state(m, r, h);
  EXPECT_NEAR((p.x_W - r.sample.x_W).norm(), 0.0, 1e-12);
  EXPECT_NEAR(p.v_W.norm(), 0.0, 1e-12);
}

TEST(StatePredictor, ACompensatedLossStillHovers) {
  const VehicleModel m = still_air();
  const Scalar loss = 2.0;
  const Scalar hover = m.mass_kg * m.gravity;
  const CommandHistory h = history_of(0, 100, [&](int) { return hover + loss; });
  PredictionRequest r;
  r.sample_ns = 100 * kMs;
  r.until_ns = 300 * kMs;
  r.f_loss_N = loss;
  EXPECT_NEAR(predict_state(m, r, h).v_W.norm(), 0.0, 1e-12);
  r.f_loss_N = 0.0;  // the same thrust without the loss climbs: a = loss / M
  EXPECT_NEAR(predict_state(m, r, h).v_W.z(), loss / m.mass_kg * 0.2, 1e-9);
}

TEST(StatePredictor, AThrustStepActsOnlyAfterTheCommandDelay) {
  const VehicleModel m = still_air();
  const Scalar hover = m.mass_kg * m.gravity;
  // Hover until 100 ms, then 1 N more.
  const CommandHistory h = history_of(0, 100, [&](int k) { return k < 20 ? hover : hover + 1.0; });
  PredictionRequest r;
  r.sample_ns = 100 * kMs;
  r.command_delay_ns = 50 * kMs;
  r.until_ns = 150 * kMs;  // the step has not reached the vehicle yet
  EXPECT_NEAR(predict_state(m, r, h).v_W.z(), 0.0, 1e-12);
  r.until_ns = 250 * kMs;  // 100 ms of it
  const Measurement p = predict_state(m, r, h);
  EXPECT_NEAR(p.v_W.z(), 0.1 / m.mass_kg, 1e-9);
  // Semi-implicit Euler in 5 ms steps: x = a (T^2 / 2 + T h / 2).
  EXPECT_NEAR(p.x_W.z(), (1.0 / m.mass_kg) * (0.1 * 0.1 / 2 + 0.1 * 0.005 / 2), 1e-9);
}

TEST(StatePredictor, TurnsWithTheCommandedRatesAndTiltsTheThrust) {
  const VehicleModel m = still_air();
  const Scalar hover = m.mass_kg * m.gravity;
  const CommandHistory yaw = history_of(
      0, 100, [&](int) { return hover; }, Vec3(0, 0, 1.0));
  PredictionRequest r;
  r.sample_ns = 100 * kMs;
  r.until_ns = 200 * kMs;
  r.sample.euler = Vec3(0, 0, 0.3);
  const Measurement p = predict_state(m, r, yaw);
  EXPECT_NEAR(p.euler.z(), 0.4, 1e-9);
  EXPECT_NEAR(p.omega_B.z(), 1.0, 1e-12);
  // Pitching up about body y tilts the thrust towards +x.
  const CommandHistory pitch = history_of(
      0, 100, [&](int) { return hover; }, Vec3(0, 0.5, 0));
  const Measurement q = predict_state(m, r, pitch);
  EXPECT_NEAR(q.euler.y(), 0.05, 1e-9);
  EXPECT_GT(q.v_W.x(), 0.0);
}

TEST(StatePredictor, FliesAnAttitudeCommandAsTheAutopilotsAttitudeLoop) {
  const VehicleModel m = still_air();
  const Scalar hover = m.mass_kg * m.gravity;
  CommandHistory h;
  SentCommand c;
  c.f_th_N = hover;
  c.attitude = true;
  c.q_WB_d = math::quaternion_from_euler(Vec3(0.1, 0, 0));
  c.yaw_rate = 0.5;
  for (int k = 0; k < 200; ++k) {
    c.t_ns = k * 5 * kMs;
    h.push(c);
  }
  PredictionRequest r;
  r.sample_ns = 0;
  r.until_ns = 100 * kMs;
  // Roll: first order at 6.5/s from 0 towards 0.1 rad (small angles): 0.1 (1 - e^-0.65).
  const Measurement p = predict_state(m, r, h);
  EXPECT_NEAR(p.euler.x(), 0.1 * (1 - std::exp(-0.65)), 0.004);
  EXPECT_GT(p.euler.z(), 0.0) << "the yaw feed-forward turns it";
  r.until_ns = 900 * kMs;
  EXPECT_NEAR(predict_state(m, r, h).euler.x(), 0.1, 0.005);
}

TEST(StatePredictor, GivesTheSampleBackWithoutHistoryOrOnNonFiniteInput) {
  const VehicleModel m = still_air();
  PredictionRequest r;
  r.sample.x_W = Vec3(1, 1, 1);
  r.sample_ns = 0;
  r.until_ns = 100 * kMs;
  EXPECT_EQ(predict_state(m, r, CommandHistory{}).x_W, r.sample.x_W);
  const CommandHistory bad =
      history_of(0, 10, [](int) { return std::numeric_limits<Scalar>::infinity(); });
  const Measurement p = predict_state(m, r, bad);
  EXPECT_EQ(p.x_W, r.sample.x_W);
  EXPECT_TRUE(p.v_W.allFinite());
}

TEST(StatePredictor, AllocatesNothing) {
  const VehicleModel m;
  const CommandHistory h = history_of(
      0, 512, [&](int k) { return 8.0 + 0.01 * k; }, Vec3(0.1, 0.2, 0.3));
  PredictionRequest r;
  r.sample.v_W = Vec3(1, 0.5, -0.2);
  r.sample_ns = 1000 * kMs;
  r.until_ns = 1200 * kMs;
  r.command_delay_ns = 100 * kMs;
  const test::AllocationCounter counter;
  Scalar sum = 0;
  for (int i = 0; i < 100; ++i) sum += predict_state(m, r, h).x_W.sum();
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace supertwist::control
