// Writing a run's results: DIR/log.csv (its text: record/log_csv.hpp), DIR/summary.json,
// DIR/scenario.yaml.
//
// Atomicity: every file is first written in full to a hidden temporary name in DIR
// (".NAME.tmp.PID"), flushed and fsync'ed, then renamed over NAME; summary.json is renamed last,
// so its presence marks a complete result (an older summary.json is removed before the first
// rename, so new files never sit beside an old marker). A run killed at any moment leaves at
// most temporary files and complete files from an earlier run, never a file that looks complete
// and is not. Temporaries of these names left by dead processes are removed by the next write.
// Files other than these three are never touched.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/summary.hpp"
#include "supertwist/record/flight_log.hpp"

namespace supertwist::experiment {

/// A failure to write results (what() names the path and the OS error).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Creates DIR (and parents) if needed; throws OutputError naming it when it cannot.
void ensure_directory(const std::string& dir);

/// Writes files atomically, in the given order, as described above; the last file is the marker
/// of a complete set (removed first when there are several files, renamed last).
void write_files_atomically(const std::string& dir,
                            const std::vector<std::pair<std::string, std::string>>& files);

/// The three files of one run; summary.json last. with_log = false writes scenario.yaml and
/// summary.json only, and removes a log.csv left there by an earlier run (it would not match).
void write_run_results(const std::string& dir, const Scenario& s, const record::FlightLog& log,
                       const Summary& summary, bool with_timing = true, bool with_log = true);

}  // namespace supertwist::experiment
