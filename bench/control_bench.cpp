// BM_ControlStep: one full 200 Hz step of the paper's method (observer (7)-(8) + controller
// (10)-(14) + thrust normalisation), on a state that moves along the paper's circle so that every
// branch (sig, sign, trig of (13c)-(14)) does real work. Target: <= 150 ns median.
#include <benchmark/benchmark.h>

#include <cmath>

#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/control/reference/trajectory.hpp"

namespace {

using namespace supertwist;

void BM_ControlStep(benchmark::State& state) {
  control::FaultTolerantController ftc;
  const control::CircleTrajectory circle;
  constexpr Scalar dt = 0.005;
  // A precomputed ring of measurements near the reference (noise-like offsets), so the benchmark
  // times the control step and not the generation of its inputs.
  constexpr int kN = 1024;
  static control::Measurement ys[kN];
  static control::TrajectoryPoint refs[kN];
  for (int i = 0; i < kN; ++i) {
    const Scalar t = i * dt;
    refs[i] = circle.sample(t);
    ys[i].x_W = refs[i].position +
                Vec3(0.01 * std::sin(7.0 * t), 0.01 * std::cos(5.0 * t), 0.005 * std::sin(3.0 * t));
    ys[i].v_W = refs[i].velocity + Vec3(0.02 * std::cos(4.0 * t), 0.01, -0.01 * std::sin(9.0 * t));
    ys[i].euler = Vec3(0.02 * std::sin(t), 0.025 * std::cos(t), 0.001 * std::sin(2.0 * t));
    ys[i].omega_B = Vec3(0.05 * std::cos(3.0 * t), -0.04, 0.01);
  }
  int i = 0;
  for (auto _ : state) {
    const bool ok = ftc.update(ys[i], refs[i], true, dt);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(ftc.command());
    i = (i + 1) & (kN - 1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ControlStep);

}  // namespace
