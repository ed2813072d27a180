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
#include <string_view>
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

/// How write_files_atomically() writes.
struct WriteMode {
  /// Remove dead writers' temporaries of these names first (a campaign writes thousands of files
  /// into one folder and cleans it once, not at each write: each scan lists the whole folder).
  bool scan_stale = true;
  /// fsync the files and the folder (durable across a power cut). A campaign's per-run files skip
  /// it: each is checked when read back, and a torn one is flown again.
  bool durable = true;
};

/// Writes files atomically, in the given order, as described above; the last file is the marker
/// of a complete set (removed first when there are several files, renamed last).
void write_files_atomically(const std::string& dir,
                            const std::vector<std::pair<std::string, std::string>>& files,
                            WriteMode mode = {});

/// A file of DIR written piece by piece in constant memory: appended (append()) into a 1 MB buffer
/// that goes to the hidden temporary DIR/.NAME.tmp.PID, and put in place with the other files of
/// its set by write_files_atomically() (the same protocol: a killed writer leaves only the
/// temporary, which the next write removes). Destroyed without being committed, the temporary is
/// removed.
class StreamedFile {
 public:
  /// Creates DIR if needed and the temporary; throws OutputError naming it when it cannot.
  StreamedFile(const std::string& dir, const std::string& name);
  virtual ~StreamedFile();
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;
  /// Appends text (no allocation; a write failure is kept and reported by close()).
  void append(std::string_view text) noexcept;
  /// Writes what is buffered, fsyncs and closes; throws OutputError naming the file on any
  /// failure since the start. Idempotent.
  void close();
  [[nodiscard]] const std::string& dir() const noexcept { return dir_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const std::string& temp_path() const noexcept { return tmp_; }
  /// The temporary is now the final file (or was removed): nothing to clean up.
  void release() noexcept { tmp_.clear(); }

 protected:
  std::string& buffer() noexcept { return buf_; }  ///< For appending in place (see room()).
  void room(std::size_t bytes) noexcept;  ///< Flushes unless `bytes` more fit in the buffer.

 private:
  void flush() noexcept;
  void write_all(const char* p, std::size_t left) noexcept;
  std::string dir_, name_, tmp_;
  int fd_ = -1;
  int error_ = 0;  ///< errno of the first failed write
  std::string buf_;
};

/// Removes every temporary DIR/.NAME.tmp.PID whose writer PID is dead (write_files_atomically()
/// does so for its own names unless told not to).
void remove_dead_temporaries(const std::string& dir);

/// DIR/log.csv written while the flight flies (a record::LogSink): the header at construction,
/// then one line per row, formatted in place (no allocation).
class StreamedLogFile final : public StreamedFile, public record::LogSink {
 public:
  explicit StreamedLogFile(const std::string& dir);
  void on_row(const record::LogRow& row) noexcept override;
};

/// Closes the streamed files and puts them in place, then the texts, as write_files_atomically()
/// does (the last text is the marker of a complete set).
void write_files_atomically(const std::vector<StreamedFile*>& streamed,
                            const std::vector<std::pair<std::string, std::string>>& files);

/// The three files of one run; summary.json last. with_log = false writes scenario.yaml and
/// summary.json only, and removes a log.csv left there by an earlier run (it would not match).
void write_run_results(const std::string& dir, const Scenario& s, const record::FlightLog& log,
                       const Summary& summary, bool with_timing = true, bool with_log = true);
/// The same with a log that was streamed to DIR while flying (closed and renamed into place with
/// the other two files).
void write_run_results(StreamedLogFile& log, const Scenario& s, const Summary& summary,
                       bool with_timing = true);

}  // namespace supertwist::experiment
