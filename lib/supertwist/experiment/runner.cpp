#include "supertwist/experiment/runner.hpp"

#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace supertwist::experiment {

namespace {
class DropRows final : public record::LogSink {
 public:
  void on_row(const record::LogRow&) noexcept override {}
};
}  // namespace

RunResult run_scenario(const Scenario& s, const LogOutput& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::unique_ptr<control::Trajectory> traj = s.trajectory.make();
  ClosedLoop loop(s.config, *traj);
  SummaryBuilder metrics(s);
  DropRows drop;
  loop.set_step_sink(&metrics);
  loop.set_log_sink(log.sink != nullptr ? log.sink : log.keep ? nullptr : &drop);
  RunResult r;
  r.log = loop.run();
  r.summary = metrics.finish(r.log, loop.logged_rows());
  r.summary.calibration = loop.calibration();
  if (const sim::Battery& b = loop.simulator().battery(); b.params().enabled) {
    r.summary.battery =
        BatteryReport{b.params().initial_charge, b.soc(),      b.used_mAh(), b.voltage(),
                      b.thrust_ratio(),          b.px4_scale()};
  }
  if (loop.calibration() && !loop.calibration()->accepted && !r.summary.crashed()) {
    // Refused: the run ended after the calibration hover (closed_loop.hpp), the mission unflown.
    r.summary.status = FlightStatus::kNotFlown;
    r.summary.failure = "hover calibration refused: " + control::refusal_text(*loop.calibration());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.summary.wall_time_s = wall;
  const double flown = loop.logged_rows() == 0 ? 0.0 : loop.last_row_time();
  r.summary.real_time_factor = wall > 0 ? flown / wall : 0.0;
  return r;
}

unsigned default_jobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : n;
}

std::vector<RunResult> run_scenarios(const std::vector<Scenario>& scenarios, unsigned jobs,
                                     const ProgressFn& progress,
                                     const std::vector<LogOutput>& logs) {
  if (!logs.empty() && logs.size() != scenarios.size())
    throw std::invalid_argument("run_scenarios: one log output per scenario");
  std::vector<RunResult> results(scenarios.size());
  if (jobs == 0) jobs = default_jobs();
  jobs =
      std::min<unsigned>(jobs, static_cast<unsigned>(std::max<std::size_t>(1, scenarios.size())));
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mu;
  std::exception_ptr first_error;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= scenarios.size()) return;
      try {
        results[i] = run_scenario(scenarios[i], logs.empty() ? LogOutput{} : logs[i]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!first_error) first_error = std::current_exception();
        return;
      }
      std::lock_guard<std::mutex> lock(mu);
      ++done;
      if (progress) progress(i, done, scenarios.size());
    }
  };
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < jobs; ++k) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
  return results;
}

}  // namespace supertwist::experiment
