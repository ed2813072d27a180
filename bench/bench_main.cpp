// The benchmark program's main: Google Benchmark's console output, then a table of our figures
// beside their yardsticks (yardstick_bench.cpp) as ratios from this same run, and the campaign's
// throughput per core. With --benchmark_repetitions the medians are compared; with a filter that
// leaves one side out, its row says so.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "supertwist/experiment/runner.hpp"

namespace {

/// Console output as usual; remembers each benchmark's time (the median aggregate when there is
/// one, else its single run) and counters for the table printed at the end.
class RatioReporter final : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type == Run::RT_Aggregate && !median) continue;
      const std::string& args = r.run_name.args;
      const std::string name = r.run_name.function_name + (args.empty() ? "" : "/" + args);
      Seen& s = seen_[name];
      if (s.median && !median) continue;  // a median already beats single runs
      s.median = median;
      s.ns = r.GetAdjustedRealTime() * 1e9 / benchmark::GetTimeUnitMultiplier(r.time_unit);
      for (const auto& [key, c] : r.counters) s.counters[key] = c.value;
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nAgainst the yardsticks (this run, %s):\n",
                any_median() ? "medians" : "single runs; --benchmark_repetitions=5 for medians");
    ratio("BM_Flight60s", "BM_YardstickFlight60s", "60 s paper flight vs bare RK4 + SE(3) loop");
    ratio("BM_ControlStep", "BM_YardstickSE3Step", "200 Hz control step vs plain SE(3) step");
    campaign(1, "campaign of 60 s flights, one at a time");
    campaign(supertwist::experiment::LockstepFlights::kDefaultWidth,
             "campaign, in lock-step (sweep's default)");
  }

 private:
  struct Seen {
    bool median = false;
    double ns = 0.0;
    std::map<std::string, double> counters;
  };

  void campaign(std::size_t lockstep, const char* what) const {
    const auto one = seen_.find("BM_Campaign/1/100/" + std::to_string(lockstep));
    const auto two = seen_.find("BM_Campaign/2/100/" + std::to_string(lockstep));
    if (one == seen_.end() || two == seen_.end()) return;
    const double f1 = one->second.counters.at("flights_per_s");
    const double f2 = two->second.counters.at("flights_per_s");
    std::printf("  %-44s %8.1f flights/s on 1 job, %.1f on 2 (%.1f per core): efficiency %.1f %%\n",
                what, f1, f2, f2 / 2, 100.0 * f2 / (2 * f1));
  }

  [[nodiscard]] bool any_median() const {
    for (const auto& [name, s] : seen_) {
      if (s.median) return true;
    }
    return false;
  }

  void ratio(const char* ours, const char* yardstick, const char* what) const {
    const auto a = seen_.find(ours), b = seen_.find(yardstick);
    if (a == seen_.end() || b == seen_.end()) {
      std::printf("  %-44s (not run: %s)\n", what, a == seen_.end() ? ours : yardstick);
      return;
    }
    auto show = [](double ns) {
      char buf[32];
      if (ns >= 1e6)
        std::snprintf(buf, sizeof buf, "%.2f ms", ns * 1e-6);
      else
        std::snprintf(buf, sizeof buf, "%.0f ns", ns);
      return std::string(buf);
    };
    std::printf("  %-44s %10s vs %10s: %.2fx\n", what, show(a->second.ns).c_str(),
                show(b->second.ns).c_str(), a->second.ns / b->second.ns);
  }

  std::map<std::string, Seen> seen_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
