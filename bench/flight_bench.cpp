// BM_Flight60s: the paper's 60 s flight in the simulator -- circle x_d = [cos 0.5t, sin 0.5t, 1.5],
// abrupt additive fault 1.0 m/s^2 from 15 to 45 s, compensation on until 30 s; 1 kHz physics (RK4)
// and inner rate loop, 200 Hz observer + controller, 120 Hz mocap with the default noise and
// latency, the 200 Hz log (12000 rows) kept in memory. Target: <= 20 ms median (>= 3000x real
// time).
#include <benchmark/benchmark.h>

#include <array>

#include "supertwist/control/reference/trajectory.hpp"
#include "supertwist/experiment/closed_loop.hpp"
#include "supertwist/fault/fault_profile.hpp"
#include "supertwist/sim/plant_batch.hpp"
#include "supertwist/sim/rk4.hpp"

namespace {

using namespace supertwist;

experiment::ClosedLoopConfig paper_flight() {
  experiment::ClosedLoopConfig c;
  c.duration_s = 60.0;
  c.fault.type = fault::FaultType::kAdditive;
  c.fault.profile = fault::Profile::abrupt(1.0, 15.0, 45.0);
  c.compensation = fault::CompensationWindow{0.0, 30.0};
  return c;
}

void BM_Flight60s(benchmark::State& state) {
  const control::CircleTrajectory circle;
  experiment::ClosedLoop loop(paper_flight(), circle);
  std::size_t rows = 0;
  for (auto _ : state) {
    record::FlightLog log = loop.run();
    rows = log.rows.size();
    benchmark::DoNotOptimize(log.rows.data());
  }
  state.counters["rows"] = static_cast<double>(rows);
  state.counters["x_realtime"] = benchmark::Counter(60.0 * static_cast<double>(state.iterations()),
                                                    benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Flight60s)->Unit(benchmark::kMillisecond);

// One physics tick of the simulator alone (plant RK4 + inner loop + sensors).
void BM_SimulatorTick(benchmark::State& state) {
  sim::SimulatorParams p;
  const Scalar hover_f = p.vehicle.mass_kg * p.vehicle.gravity / 4.0;
  sim::Simulator s(
      p,
      sim::make_state({0, 0, 1}, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Constant(hover_f)),
      1);
  s.set_setpoint({p.vehicle.hover_thrust(), Vec3::Zero()});
  for (auto _ : state) {
    s.step();
    benchmark::DoNotOptimize(s.state().data());
  }
}
BENCHMARK(BM_SimulatorTick);

}  // namespace

namespace {

// One plant step alone, on a tumbling, moving state with unequal motor commands (put back every
// 1000 steps to stay in the flight envelope): BM_PlantStep is the simulator's
// (QuadrotorModel::step: the motor lag exactly, the rigid body by RK4), BM_PlantStepGenericRk4 the
// generic integrator (rk4.hpp on derivative(), all 17 states) on the same ODE.
template <typename Step>
void time_plant_step(benchmark::State& state, Step step) {
  const sim::State x0 = sim::make_state({0, 0, 1}, {1.0, -0.5, 0.3}, {0.3, -0.2, 0.5},
                                        {2.0, -1.5, 1.0}, Vec4(1.6, 2.4, 2.0, 1.8));
  sim::State x = x0;
  sim::PlantInput u;
  u.motor_thrust_cmd_N = Vec4(2.05, 1.9, 2.1, 1.95);
  long k = 0;
  for (auto _ : state) {
    step(x, u);
    benchmark::DoNotOptimize(x.data());
    if (++k % 1000 == 0) x = x0;
  }
}

void BM_PlantStep(benchmark::State& state) {
  const sim::QuadrotorModel model;
  const sim::QuadrotorModel::StepCoefficients c = model.step_coefficients(1e-3);
  time_plant_step(state, [&](sim::State& x, const sim::PlantInput& u) { model.step(x, u, c); });
}
BENCHMARK(BM_PlantStep);

void BM_PlantStepGenericRk4(benchmark::State& state) {
  const sim::QuadrotorModel model;
  time_plant_step(state, [&](sim::State& x, const sim::PlantInput& u) {
    sim::rk4_step(model, x, u, 1e-3);
    sim::QuadrotorModel::normalize(x);
  });
}
BENCHMARK(BM_PlantStepGenericRk4);

// The same step of kPlantLanes vehicles at once (plant_batch.hpp), each lane bit for bit
// BM_PlantStep's: the time is per batch; vehicles_per_s counts the lanes.
void BM_PlantStepLanes(benchmark::State& state) {
  const sim::QuadrotorModel model;
  const sim::QuadrotorModel::StepCoefficients c = model.step_coefficients(1e-3);
  const sim::QuadrotorModel::StepConstants k = model.step_constants();
  std::array<sim::State, sim::kPlantLanes> x{};
  std::array<sim::PlantLane, sim::kPlantLanes> lanes{};
  std::size_t batches = 0;
  time_plant_step(state, [&](sim::State& x0, const sim::PlantInput& u) {
    for (std::size_t l = 0; l < lanes.size(); ++l) {
      if (batches % 1000 == 0) x[l] = x0;
      lanes[l] = sim::PlantLane{&x[l], &u, &c, &k};
    }
    sim::step_plants(lanes);
    ++batches;
  });
  state.counters["vehicles_per_s"] =
      benchmark::Counter(static_cast<double>(batches * lanes.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantStepLanes);

}  // namespace
