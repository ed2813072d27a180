// BM_Campaign/JOBS/RUNS/LOCKSTEP: Monte Carlo throughput. The paper's abrupt-additive 60 s flight,
// seeds varied per run (the campaign's own per-run seeds), summaries only (no files), on 1 and 2
// worker threads, each flying one flight at a time (LOCKSTEP 1) or the default group in lock-step
// (8: LockstepFlights, what sweep does). Counters: flights per second and per second per core;
// parallel efficiency at 2 jobs is flights_per_s(2) / (2 * flights_per_s(1)).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <numeric>

#include "supertwist/experiment/campaign.hpp"

namespace {

using namespace supertwist::experiment;

void BM_Campaign(benchmark::State& state) {
  const auto jobs = static_cast<unsigned>(state.range(0));
  const std::size_t runs = static_cast<std::size_t>(state.range(1));
  const std::size_t lockstep = static_cast<std::size_t>(state.range(2));
  const Campaign c = parse_campaign(
      "base: " + std::string(SUPERTWIST_SOURCE_DIR) +
          "/scenarios/paper/abrupt_additive.yaml\nruns: " + std::to_string(runs) + "\n",
      "bench.yaml", ".");
  std::vector<std::size_t> idx(runs);
  std::iota(idx.begin(), idx.end(), 0);
  std::size_t flights = 0;
  for (auto _ : state) {
    const std::vector<RunRow> rows = run_campaign("", c, idx, jobs, {}, lockstep);
    benchmark::DoNotOptimize(rows.data());
    flights += rows.size();
  }
  state.counters["flights_per_s"] =
      benchmark::Counter(static_cast<double>(flights), benchmark::Counter::kIsRate);
  state.counters["flights_per_s_per_core"] =
      benchmark::Counter(static_cast<double>(flights) / jobs, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Campaign)
    ->Args({1, 100, 1})
    ->Args({2, 100, 1})
    ->Args({1, 100, static_cast<std::int64_t>(LockstepFlights::kDefaultWidth)})
    ->Args({2, 100, static_cast<std::int64_t>(LockstepFlights::kDefaultWidth)})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
