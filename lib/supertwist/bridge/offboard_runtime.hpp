// `supertwist fly` without the command line: the real-time loop that drives an OffboardBridge on
// absolute CLOCK_MONOTONIC deadlines (clock_nanosleep TIMER_ABSTIME) at the mission's controller
// rate, the flight recorder (DIR/log.csv appended and fsync'ed at least once a second, so a crash
// leaves a valid partial CSV, and a flight that never started leaves the header only) and the
// events on stderr as STATUSTEXT-style lines. It returns what the flight measured (FlyRunResult:
// outcome, log, events, link counters, loop timing); `supertwist fly` (apps/supertwist/
// fly_command.cpp) composes DIR/summary.json from it and writes it with DIR/scenario.yaml.
// Exit status (fly_exit_status): 0 the mission was completed, or cut short by the user's first
// SIGINT/SIGTERM and landed by fly (status "aborted"); 1 not flown, cut short by a failsafe, a hard
// touchdown (status "crashed"), or stopped at once by a second signal (not landed by fly).
// If a deadline is missed by more than a period, the missed deadlines are skipped (counted), never
// caught up in a burst.
#pragma once

#include <csignal>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "supertwist/bridge/loop_timing.hpp"
#include "supertwist/bridge/offboard_bridge.hpp"
#include "supertwist/record/flight_log.hpp"

namespace supertwist::bridge {

/// The output directory or DIR/log.csv cannot be created or written: "PATH: problem (reason)".
class RecorderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Appends log rows to DIR/log.csv: docs/design.md's columns then state_age, failsafe, phase,
/// offboard.
class FlightRecorder {
 public:
  /// Creates DIR if needed, truncates DIR/log.csv and removes a stale DIR/summary.json. Throws
  /// RecorderError.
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

/// One line per event: "[fly] t=12.345 WARN state_timeout: state 101 ms old ...".
std::string format_event(const BridgeEvent& e);

struct FlyRunOptions {
  std::string out_dir;
  bool quiet = false;  ///< Events still go to stderr; the progress line does not.
  /// Incremented by the signal handler: 1 -> land, 2 -> stop at once (the log is still written).
  const volatile std::sig_atomic_t* signals = nullptr;
  /// The latest signal's number (SIGINT, SIGTERM), for the event and failure texts; may be null.
  const volatile std::sig_atomic_t* signal_number = nullptr;
};

/// 0 completed, or stopped by the user and landed; 1 otherwise (see the top of this file).
int fly_exit_status(const BridgeOutcome& o) noexcept;

/// What a flight measured: everything its summary.json says besides the metrics of the log.
struct FlyRunResult {
  BridgeOutcome outcome;  ///< How the flight ended (summary.json status and failure).
  int exit_status = 1;    ///< fly_exit_status(outcome).
  record::FlightLog log;  ///< As recorded in log.csv (without the bridge's extra columns).
  std::vector<BridgeEvent> events;
  BridgeLinkStats link;
  BridgeTimeStats time;  ///< Ages and clocks (summary.json fly.link)
  LoopTimingStats timing;
  Scalar wall_time_s = 0.0;  ///< The real-time loop, start to end [s].
  Scalar period_s = 0.0;     ///< The controller period [s].
  Scalar duration_s = 0.0;   ///< The mission length [s] (OffboardBridge::duration_s()).
  BridgePhase final_phase = BridgePhase::kConnecting;
  bool failed = false;                 ///< Start-up failed (OffboardBridge::failed()).
  bool armed_by_bridge = false;        ///< OffboardBridgeParams::arm.
  std::optional<std::string> vehicle;  ///< The vehicle's UDP address, once it was heard.
  /// The hover calibration's result (OffboardBridge::calibration()); empty without one.
  std::optional<control::HoverCalibrationResult> calibration;
};

/// The result of `bridge` as it stands, with the loop's timing and wall time.
FlyRunResult flight_result(const OffboardBridge& bridge, const LoopTimingStats& timing,
                           Scalar wall_time_s);

/// Runs the bridge until finished() (or a second signal), recording DIR/log.csv as it goes, and
/// returns what it measured. The bridge must use a MonotonicClock. Throws RecorderError.
FlyRunResult run_offboard_realtime(OffboardBridge& bridge, const FlyRunOptions& opt);

}  // namespace supertwist::bridge
