#include "supertwist/experiment/runner.hpp"

#include <algorithm>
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

struct LockstepFlights::Flight {
  Flight(std::size_t t, Scenario s, const LogOutput& log)
      : tag(t),
        scenario(std::move(s)),
        traj(scenario.trajectory.make()),
        loop(scenario.config, *traj),
        metrics(scenario) {
    loop.set_step_sink(&metrics);
    loop.set_log_sink(log.sink != nullptr ? log.sink : log.keep ? nullptr : &drop);
    loop.reset();
  }
  RunResult finish();

  std::size_t tag;
  Scenario scenario;
  std::unique_ptr<control::Trajectory> traj;
  ClosedLoop loop;
  SummaryBuilder metrics;
  DropRows drop;
  double wall_s = 0.0;
};

RunResult LockstepFlights::Flight::finish() {
  RunResult r;
  r.log = loop.take_log();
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
  r.summary.wall_time_s = wall_s;
  const double flown = loop.logged_rows() == 0 ? 0.0 : loop.last_row_time();
  r.summary.real_time_factor = wall_s > 0 ? flown / wall_s : 0.0;
  return r;
}

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

LockstepFlights::LockstepFlights(std::size_t width) : width_(width), mark_(now_s()) {
  if (width_ == 0) throw std::invalid_argument("LockstepFlights: a width of at least 1 flight");
  flights_.reserve(width_);
  loops_.reserve(width_);
}

LockstepFlights::~LockstepFlights() = default;

void LockstepFlights::share_time() {
  const double now = now_s();
  if (!flights_.empty()) {
    const double each = (now - mark_) / static_cast<double>(flights_.size());
    for (const std::unique_ptr<Flight>& f : flights_) f->wall_s += each;
  }
  mark_ = now;
}

void LockstepFlights::add(std::size_t tag, const Scenario& s, const LogOutput& log) {
  if (full()) throw std::logic_error("LockstepFlights::add: the group is full");
  share_time();
  flights_.push_back(std::make_unique<Flight>(tag, s, log));
  loops_.push_back(&flights_.back()->loop);
}

std::vector<std::pair<std::size_t, RunResult>> LockstepFlights::fly_until_one_ends() {
  if (empty()) throw std::logic_error("LockstepFlights::fly_until_one_ends: no flight");
  if (loops_.size() == 1) {
    while (loops_[0]->step()) {  // alone: the plant's own step, no lanes to fill
    }
  } else {
    while (ClosedLoop::step_together(loops_) == loops_.size()) {
    }
  }
  share_time();
  std::vector<std::pair<std::size_t, RunResult>> ended;
  try {
    for (const std::unique_ptr<Flight>& f : flights_) {
      if (f->loop.finished()) ended.emplace_back(f->tag, f->finish());
    }
  } catch (...) {  // a summary that could not be made: the group is given up
    flights_.clear();
    loops_.clear();
    throw;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < flights_.size(); ++i) {
    if (flights_[i]->loop.finished()) continue;
    loops_[kept] = &flights_[i]->loop;
    flights_[kept++] = std::move(flights_[i]);
  }
  flights_.resize(kept);
  loops_.resize(kept);
  return ended;
}

RunResult run_scenario(const Scenario& s, const LogOutput& log) {
  LockstepFlights one(1);
  one.add(0, s, log);
  return std::move(one.fly_until_one_ends().front().second);
}

unsigned default_jobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : n;
}

std::vector<RunResult> run_scenarios(const std::vector<Scenario>& scenarios, unsigned jobs,
                                     const ProgressFn& progress, const std::vector<LogOutput>& logs,
                                     std::size_t lockstep) {
  if (!logs.empty() && logs.size() != scenarios.size())
    throw std::invalid_argument("run_scenarios: one log output per scenario");
  if (lockstep == 0) throw std::invalid_argument("run_scenarios: lockstep must be at least 1");
  std::vector<RunResult> results(scenarios.size());
  if (jobs == 0) jobs = default_jobs();
  jobs =
      std::min<unsigned>(jobs, static_cast<unsigned>(std::max<std::size_t>(1, scenarios.size())));
  // No wider than gives each thread its share: four flights on two threads fly two by two.
  const std::size_t width = std::clamp<std::size_t>(scenarios.size() / jobs, 1, lockstep);
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mu;
  std::exception_ptr first_error;
  std::atomic<bool> stop{false};
  auto worker = [&] {
    try {
      LockstepFlights group(width);
      for (;;) {
        // A thread's share of what is left at most: near the end, the last flights spread over
        // every thread instead of filling one group while the others wait.
        const std::size_t handed = std::min(next.load(), scenarios.size());
        std::size_t take = std::max<std::size_t>(1, (scenarios.size() - handed + jobs - 1) / jobs);
        while (!group.full() && !stop && take-- > 0) {
          const std::size_t i = next.fetch_add(1);
          if (i >= scenarios.size()) break;
          group.add(i, scenarios[i], logs.empty() ? LogOutput{} : logs[i]);
        }
        if (group.empty() || stop) return;
        for (auto& [i, r] : group.fly_until_one_ends()) {
          results[i] = std::move(r);
          std::lock_guard<std::mutex> lock(mu);
          ++done;
          if (progress) progress(i, done, scenarios.size());
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!first_error) first_error = std::current_exception();
      stop = true;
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
