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

/// Flies one scenario and computes its summary (with wall time and real-time factor).
RunResult run_scenario(const Scenario& s);

/// Called after each flight finishes (from a worker thread, serialised): index, done count, total.
using ProgressFn = std::function<void(std::size_t index, std::size_t done, std::size_t total)>;

/// Flies every scenario on `jobs` threads (0: all cores); results are in the input order.
std::vector<RunResult> run_scenarios(const std::vector<Scenario>& scenarios, unsigned jobs = 0,
                                     const ProgressFn& progress = {});

/// The number of worker threads `jobs` = 0 means (hardware threads, at least 1).
unsigned default_jobs();

}  // namespace supertwist::experiment
