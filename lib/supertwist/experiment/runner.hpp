// Running scenarios: one flight, or many in parallel on worker threads. Each flight is a pure
// function of its scenario (own generator, own seed), so results do not depend on the number of
// threads or the order in which they finish.
#pragma once

#include <functional>
#include <vector>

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

/// Called after each flight finishes (from a worker thread, serialised): index, done count, total.
using ProgressFn = std::function<void(std::size_t index, std::size_t done, std::size_t total)>;

/// Flies every scenario on `jobs` threads (0: all cores); results are in the input order. Logs are
/// kept in memory, or go where logs[i] says (logs empty, or one per scenario).
std::vector<RunResult> run_scenarios(const std::vector<Scenario>& scenarios, unsigned jobs = 0,
                                     const ProgressFn& progress = {},
                                     const std::vector<LogOutput>& logs = {});

/// The number of worker threads `jobs` = 0 means (hardware threads, at least 1).
unsigned default_jobs();

}  // namespace supertwist::experiment
