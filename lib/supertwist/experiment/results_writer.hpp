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
/// scan_stale = false skips the removal of dead writers' temporaries (a campaign writes thousands
/// of files into one folder and cleans it once, not at each write).
void write_files_atomically(const std::string& dir,
                            const std::vector<std::pair<std::string, std::string>>& files,
                            bool scan_stale = true);

/// DIR/log.csv written while the flight flies, in constant memory: the header at construction,
/// then each row (on_row) into a 1 MB buffer appended to the hidden temporary DIR/.log.csv.tmp.PID.
/// write_run_results() puts it in place with the other two files (the same protocol: a killed run
/// leaves only the temporary, which the next write removes). Destroyed without being committed,
/// the temporary is removed.
class StreamedLogFile final : public record::LogSink {
 public:
  /// Creates DIR if needed and the temporary; throws OutputError naming it when it cannot.
  explicit StreamedLogFile(const std::string& dir);
  ~StreamedLogFile() override;
  StreamedLogFile(const StreamedLogFile&) = delete;
  StreamedLogFile& operator=(const StreamedLogFile&) = delete;
  /// Appends one row (no allocation; a write failure is kept and reported by close()).
  void on_row(const record::LogRow& row) noexcept override;
  /// Writes what is buffered, fsyncs and closes; throws OutputError naming the file on any
  /// failure since the start. Idempotent.
  void close();
  [[nodiscard]] const std::string& dir() const noexcept { return dir_; }
  [[nodiscard]] const std::string& temp_path() const noexcept { return tmp_; }
  /// The temporary is now the final file (or was removed): nothing to clean up.
  void release() noexcept { tmp_.clear(); }

 private:
  void flush() noexcept;
  std::string dir_, tmp_;
  int fd_ = -1;
  int error_ = 0;  ///< errno of the first failed write
  std::string buf_;
};

/// The three files of one run; summary.json last. with_log = false writes scenario.yaml and
/// summary.json only, and removes a log.csv left there by an earlier run (it would not match).
void write_run_results(const std::string& dir, const Scenario& s, const record::FlightLog& log,
                       const Summary& summary, bool with_timing = true, bool with_log = true);
/// The same with a log that was streamed to DIR while flying (closed and renamed into place with
/// the other two files).
void write_run_results(StreamedLogFile& log, const Scenario& s, const Summary& summary,
                       bool with_timing = true);

}  // namespace supertwist::experiment
