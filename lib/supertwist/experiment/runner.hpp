// Running scenarios: one flight, or many in parallel on worker threads. Each flight is a pure
// function of its scenario (own generator, own seed), so results do not depend on the number of
// threads or the order in which they finish.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "supertwist/experiment/closed_loop.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/summary.hpp"
#include "supertwist/record/flight_log.hpp"

namespace supertwist::experiment {

struct RunResult {
  record::FlightLog log;
  Summary summary;
};

/// Where a flight's log rows go (the metrics are computed from every step either way).
struct LogOutput {
  /// Rows are handed to this sink as they are flown (RunResult::log then holds only the crash
  /// fields): constant memory at any duration. nullptr: kept in RunResult::log.
  record::LogSink* sink = nullptr;
  bool keep = true;  ///< false (and no sink): the rows are dropped (campaigns need only metrics).
};

/// Flies one scenario and computes its summary (with wall time and real-time factor).
RunResult run_scenario(const Scenario& s, const LogOutput& log = {});

/// Flights flown side by side on one thread, in lock-step: each physics tick steps every one of
/// them (ClosedLoop::step_together), their plants together across SIMD lanes. Each flight's result
/// is the one run_scenario() gives, bit for bit (but for its wall time: the group's time while it
/// flew, shared equally among the flights then in the air). A flight leaves the group as it ends,
/// and a new one can take its place, so that the lanes stay full. (`run`, `paper`, `compare` and
/// `sweep` fly their flights this way.)
class LockstepFlights {
 public:
  /// The default group: two of the plant's SIMD batches, found the fastest on a 2-core x86-64.
  static constexpr std::size_t kDefaultWidth = 8;
  /// `width` >= 1 flights at a time (1: one after the other, as run_scenario()).
  explicit LockstepFlights(std::size_t width = kDefaultWidth);
  ~LockstepFlights();
  LockstepFlights(const LockstepFlights&) = delete;
  LockstepFlights& operator=(const LockstepFlights&) = delete;

  [[nodiscard]] std::size_t width() const noexcept { return width_; }
  [[nodiscard]] std::size_t size() const noexcept { return flights_.size(); }
  [[nodiscard]] bool full() const noexcept { return size() >= width_; }
  [[nodiscard]] bool empty() const noexcept { return flights_.empty(); }
  /// Starts flying `s` (copied) as flight `tag`; needs !full(). Throws as run_scenario() does.
  void add(std::size_t tag, const Scenario& s, const LogOutput& log = {});
  /// Steps until at least one flight has ended; returns the ended ones (tag and result), which
  /// have left the group. Needs !empty(). If an ended flight's summary cannot be made (it throws
  /// as run_scenario() would), the group is emptied and the exception propagates.
  std::vector<std::pair<std::size_t, RunResult>> fly_until_one_ends();

 private:
  struct Flight;
  std::size_t width_;
  std::vector<std::unique_ptr<Flight>> flights_;
  std::vector<ClosedLoop*> loops_;
  double mark_ = 0.0;  // steady clock [s] at the last change of the group
  void share_time();   // the time since mark_, to each flight in the air
};

/// Called after each flight finishes (from a worker thread, serialised): index, done count, total.
using ProgressFn = std::function<void(std::size_t index, std::size_t done, std::size_t total)>;

/// Flies every scenario on `jobs` threads (0: all cores), each thread up to `lockstep` flights
/// at a time in lock-step (LockstepFlights; 1: one after the other); results are in the input
/// order and the same whatever jobs and lockstep are. Logs are kept in memory, or go where
/// logs[i] says (logs empty, or one per scenario).
std::vector<RunResult> run_scenarios(const std::vector<Scenario>& scenarios, unsigned jobs = 0,
                                     const ProgressFn& progress = {},
                                     const std::vector<LogOutput>& logs = {},
                                     std::size_t lockstep = LockstepFlights::kDefaultWidth);

/// The number of worker threads `jobs` = 0 means (hardware threads, at least 1).
unsigned default_jobs();

}  // namespace supertwist::experiment
