// `supertwist fly` without the command line: the real-time loop that drives an OffboardBridge on
// absolute CLOCK_MONOTONIC deadlines (clock_nanosleep TIMER_ABSTIME) at the scenario's controller
// rate, the flight recorder (DIR/log.csv appended and fsync'ed at least once a second, so a crash
// leaves a valid partial CSV, and a flight that never started leaves the header only);
// DIR/scenario.yaml and DIR/summary.json written atomically at the end; the events on stderr as
// STATUSTEXT-style lines, and the summary: `run`'s fields with "status" ("completed", "not_flown",
// "aborted"), "complete" (status == completed) and "failure" (why not, or null) from the bridge's
// outcome(), plus "fly": events, failsafes, link counters and loop timing.
// Exit status (fly_exit_status): 0 the mission was completed, or cut short by the user's first
// SIGINT/SIGTERM and landed by fly (status "aborted"); 1 not flown, cut short by a failsafe, or
// stopped at once by a second signal (not landed by fly).
// If a deadline is missed by more than a period, the missed deadlines are skipped (counted), never
// caught up in a burst.
#pragma once

#include <csignal>
#include <cstdio>
#include <string>

#include "supertwist/bridge/loop_timing.hpp"
#include "supertwist/bridge/offboard_bridge.hpp"
#include "supertwist/experiment/scenario.hpp"

namespace supertwist::bridge {

/// Appends log rows to DIR/log.csv: docs/design.md's columns then state_age, failsafe, phase, offboard.
class FlightRecorder {
 public:
  /// Truncates DIR/log.csv and removes a stale DIR/summary.json. Throws experiment::OutputError.
  explicit FlightRecorder(const std::string& dir);
  FlightRecorder(const FlightRecorder&) = delete;
  FlightRecorder& operator=(const FlightRecorder&) = delete;
  ~FlightRecorder();
  /// Appends the rows not written yet; fsync when `sync` (the caller does it once a second).
  void append(const record::FlightLog& log, const std::vector<BridgeRowExtra>& extra, bool sync);
  [[nodiscard]] std::size_t rows_written() const noexcept { return written_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::size_t written_ = 0;
  std::string buffer_;
};

/// summary.json of a `fly` flight: summarize() of the log, then the "fly" object.
std::string fly_summary_json(const experiment::Scenario& s, const OffboardBridge& bridge,
                             const LoopTimingStats& timing, const std::string& connect,
                             Scalar wall_time_s);

/// One line per event: "[fly] t=12.345 WARN state_timeout: state 101 ms old ...".
std::string format_event(const BridgeEvent& e);

struct FlyRunOptions {
  std::string out_dir;
  std::string connect;  ///< For the summary.
  bool quiet = false;   ///< Events still go to stderr; the progress line does not.
  /// Incremented by the signal handler: 1 -> land, 2 -> stop at once (the log is still written).
  const volatile std::sig_atomic_t* signals = nullptr;
  /// The latest signal's number (SIGINT, SIGTERM), for the event and failure texts; may be null.
  const volatile std::sig_atomic_t* signal_number = nullptr;
};

/// 0 completed, or stopped by the user and landed; 1 otherwise (see the top of this file).
int fly_exit_status(const BridgeOutcome& o) noexcept;

struct FlyRunResult {
  BridgeOutcome outcome;  ///< How the flight ended (summary.json status and failure).
  int exit_status = 1;    ///< fly_exit_status(outcome).
  LoopTimingStats timing;
};

/// Runs the bridge until finished() (or a second signal), recording as it goes, then writes the
/// summary. The bridge must use a MonotonicClock.
FlyRunResult run_offboard_realtime(OffboardBridge& bridge, const experiment::Scenario& scenario,
                                   const FlyRunOptions& opt);

}  // namespace supertwist::bridge
