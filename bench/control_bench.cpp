// BM_ControlStep: one full 200 Hz step of the paper's method (observer (7)-(8) + controller
// (10)-(14) + thrust normalisation), on a state that moves along the paper's circle so that every
// branch (sig, sign, trig of (13c)-(14)) does real work. Target: <= 150 ns median.
// BM_ControlStepAdaptive: the same step, on the same inputs, with the observer's adaptive design
// (every part on: motor lag, latency alignment, implicit step, adaptive gains). Target: <= 1.2x
// BM_ControlStep's median.
// BM_PredictState: `fly`'s state-age compensation on a 100 ms link, one way: a sample 62 ms old
// carried 112 ms forward (to now + rtt/2) through 5 ms commands (control/state_predictor.hpp).
//
// The inputs are a 120 Hz motion-capture stream seen by the 200 Hz controller, as the simulator
// hands it over: 10 ms old when it arrives, then held (fresh false, older by 5 ms each step)
// until the next sample. The paper's design ignores age and freshness, so both benchmarks time
// the same measurements.
#include <benchmark/benchmark.h>

#include <cmath>

#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/control/reference/trajectory.hpp"
#include "supertwist/control/state_predictor.hpp"

namespace {

using namespace supertwist;

constexpr Scalar kDt = 0.005;
constexpr int kN = 1024;

struct Inputs {
  control::Measurement ys[kN];
  control::TrajectoryPoint refs[kN];
};

// A precomputed ring of measurements near the reference (noise-like offsets), so the benchmark
// times the control step and not the generation of its inputs.
bool fill(Inputs* p) {
  const control::CircleTrajectory circle;
  constexpr Scalar kMocapPeriod = 1.0 / 120.0, kLatency = 0.010;
  long last_sample = -1;
  for (int i = 0; i < kN; ++i) {
    const Scalar t = i * kDt;
    p->refs[i] = circle.sample(t);
    control::Measurement& y = p->ys[i];
    y.x_W = p->refs[i].position +
            Vec3(0.01 * std::sin(7.0 * t), 0.01 * std::cos(5.0 * t), 0.005 * std::sin(3.0 * t));
    y.v_W = p->refs[i].velocity + Vec3(0.02 * std::cos(4.0 * t), 0.01, -0.01 * std::sin(9.0 * t));
    y.euler = Vec3(0.02 * std::sin(t), 0.025 * std::cos(t), 0.001 * std::sin(2.0 * t));
    y.omega_B = Vec3(0.05 * std::cos(3.0 * t), -0.04, 0.01);
    // The latest sample taken at or before t - latency, and its age at t.
    const long sample = static_cast<long>(std::floor((t - kLatency) / kMocapPeriod + 1e-9));
    y.fresh = sample != last_sample;
    y.age_s = t - static_cast<Scalar>(sample) * kMocapPeriod;
    last_sample = sample;
  }
  return true;
}

const Inputs& inputs() {
  static Inputs in;
  static const bool filled = fill(&in);
  (void)filled;
  return in;
}

void run_control_step(benchmark::State& state, const control::FaultTolerantControllerParams& p) {
  control::FaultTolerantController ftc(p);
  const Inputs& in = inputs();
  int i = 0;
  for (auto _ : state) {
    const bool ok = ftc.update(in.ys[i], in.refs[i], true, kDt);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(ftc.command());
    i = (i + 1) & (kN - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ControlStep(benchmark::State& state) { run_control_step(state, {}); }
BENCHMARK(BM_ControlStep);

void BM_ControlStepAdaptive(benchmark::State& state) {
  control::FaultTolerantControllerParams p;
  p.observer.design = control::ObserverDesign::kAdaptive;  // every part on (the defaults)
  run_control_step(state, p);
}
BENCHMARK(BM_ControlStepAdaptive);

void BM_PredictState(benchmark::State& state) {
  const control::VehicleModel model;
  const Inputs& in = inputs();
  constexpr std::int64_t kMs = 1'000'000;
  control::CommandHistory history;
  for (int k = 0; k < 512; ++k) {
    history.push({k * 5 * kMs, 8.0 + 0.2 * std::sin(0.05 * k), Vec3(0.05, -0.02, 0.01)});
  }
  control::PredictionRequest r;
  r.command_delay_ns = 50 * kMs;
  int i = 0;
  for (auto _ : state) {
    r.sample = in.ys[i];
    r.sample_ns = 2000 * kMs + (i & 7) * kMs;
    r.until_ns = r.sample_ns + 112 * kMs;
    r.f_loss_N = 0.8;
    const control::Measurement p = control::predict_state(model, r, history);
    benchmark::DoNotOptimize(p);
    i = (i + 1) & (kN - 1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PredictState);

}  // namespace
