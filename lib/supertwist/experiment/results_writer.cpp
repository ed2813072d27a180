#include "supertwist/experiment/results_writer.hpp"

#include <fcntl.h>
#include <signal.h>  // NOLINT(modernize-deprecated-headers): POSIX kill() is declared here, not in <csignal>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "supertwist/record/log_csv.hpp"

namespace supertwist::experiment {

void ensure_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw OutputError(dir + ": cannot create the output directory (" +
                      (ec ? ec.message() : std::string("not a directory")) + ")");
  }
}

namespace {

std::string os_error() { return std::strerror(errno); }

void write_whole_file(const std::string& path, const std::string& text, bool durable) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(path + ": cannot create (" + os_error() + ")");
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string err = os_error();
      ::close(fd);
      throw OutputError(path + ": write failed (" + err + ")");
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if ((durable && ::fsync(fd) != 0) || ::close(fd) != 0)
    throw OutputError(path + ": cannot flush (" + os_error() + ")");
}

// Removes DIR/.NAME.tmp.PID left by a writer that was killed (PID no longer exists), so that
// repeated killed runs do not pile up temporaries. A live PID's file (another writer, or a
// recycled PID) is left alone; nothing but these temporaries of `name` is touched.
// An empty name: the temporaries of any name.
void remove_stale_temporaries(const std::string& dir, const std::string& name) {
  const std::string prefix = "." + name + ".tmp.";
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    std::size_t digits_at = prefix.size();
    if (name.empty()) {  // ".ANY.tmp.PID"
      const std::size_t at = file.rfind(".tmp.");
      if (file.empty() || file[0] != '.' || at == std::string::npos || at == 0) continue;
      digits_at = at + 5;
    } else if (file.size() <= prefix.size() || file.compare(0, prefix.size(), prefix) != 0) {
      continue;
    }
    const std::string digits = file.substr(digits_at);
    if (digits.empty()) continue;
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto pid = static_cast<pid_t>(std::stol(digits));
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) != 0 && errno == ESRCH) std::remove(it->path().c_str());
  }
}

}  // namespace

void remove_dead_temporaries(const std::string& dir) { remove_stale_temporaries(dir, ""); }

namespace {

// A file to put in place: its text, or a temporary already written (streamed) to rename.
struct Entry {
  std::string name;
  const std::string* text = nullptr;
  std::string staged;  ///< The temporary's path when already written
};

void commit_atomically(const std::string& dir, const std::vector<Entry>& files, WriteMode mode) {
  ensure_directory(dir);
  const std::string suffix = ".tmp." + std::to_string(::getpid());
  std::vector<std::pair<std::string, std::string>> staged;  // temp, final
  if (mode.scan_stale) {
    for (const Entry& f : files) {
      if (f.staged.empty()) remove_stale_temporaries(dir, f.name);
    }
  }
  try {
    for (const Entry& f : files) {
      if (!f.staged.empty()) {
        staged.emplace_back(f.staged, dir + "/" + f.name);
        continue;
      }
      const std::string tmp = dir + "/." + f.name + suffix;
      staged.emplace_back(tmp, dir + "/" + f.name);
      write_whole_file(tmp, *f.text, mode.durable);
    }
    // The last file marks a complete set. Take the old marker away before the other files are
    // replaced: a writer killed between two renames then leaves an incomplete set without a
    // marker, never new files beside an old marker that vouches for them.
    if (staged.size() > 1 && std::remove(staged.back().second.c_str()) != 0 && errno != ENOENT) {
      throw OutputError(staged.back().second + ": cannot remove the previous result (" +
                        os_error() + ")");
    }
    for (const auto& [tmp, final_path] : staged) {
      if (std::rename(tmp.c_str(), final_path.c_str()) != 0) {
        throw OutputError(final_path + ": cannot rename into place (" + os_error() + ")");
      }
    }
  } catch (...) {
    for (const auto& [tmp, final_path] : staged) std::remove(tmp.c_str());
    throw;
  }
  if (!mode.durable) return;
  // Make the renames durable too.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

constexpr std::size_t kStreamBuffer = std::size_t{1} << 20;  // [bytes]
constexpr std::size_t kMaxRowText = std::size_t{33} * 32;    // a row's text at most [bytes]

}  // namespace

void write_files_atomically(const std::string& dir,
                            const std::vector<std::pair<std::string, std::string>>& files,
                            WriteMode mode) {
  std::vector<Entry> entries;
  entries.reserve(files.size());
  for (const auto& [name, text] : files) entries.push_back(Entry{name, &text, {}});
  commit_atomically(dir, entries, mode);
}

StreamedFile::StreamedFile(const std::string& dir, const std::string& name)
    : dir_(dir), name_(name) {
  ensure_directory(dir);
  remove_stale_temporaries(dir, name);
  tmp_ = dir + "/." + name + ".tmp." + std::to_string(::getpid());
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const std::string err = os_error();
    tmp_.clear();
    throw OutputError(dir + "/" + name + ": cannot create (" + err + ")");
  }
  buf_.reserve(kStreamBuffer);
}

StreamedFile::~StreamedFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) std::remove(tmp_.c_str());
}

void StreamedFile::write_all(const char* p, std::size_t left) noexcept {
  while (left > 0 && error_ == 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno != EINTR) error_ = errno;
      continue;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

void StreamedFile::flush() noexcept {
  write_all(buf_.data(), buf_.size());
  buf_.clear();
}

void StreamedFile::room(std::size_t bytes) noexcept {
  if (buf_.size() + bytes > kStreamBuffer) flush();
}

void StreamedFile::append(std::string_view text) noexcept {
  if (fd_ < 0) return;
  room(text.size());
  if (text.size() > kStreamBuffer) {  // larger than the buffer: straight through
    write_all(text.data(), text.size());
    return;
  }
  buf_.append(text);
}

void StreamedFile::close() {
  if (fd_ < 0) return;
  flush();
  if (error_ == 0 && ::fsync(fd_) != 0) error_ = errno;
  if (::close(fd_) != 0 && error_ == 0) error_ = errno;
  fd_ = -1;
  if (error_ != 0) {
    throw OutputError(dir_ + "/" + name_ + ": write failed (" + std::string(std::strerror(error_)) +
                      ")");
  }
}

StreamedLogFile::StreamedLogFile(const std::string& dir) : StreamedFile(dir, "log.csv") {
  record::append_log_csv_header(buffer());
  buffer() += '\n';
}

void StreamedLogFile::on_row(const record::LogRow& row) noexcept {
  room(kMaxRowText);
  record::append_log_csv_row(buffer(), row);
  buffer() += '\n';
}

void write_files_atomically(const std::vector<StreamedFile*>& streamed,
                            const std::vector<std::pair<std::string, std::string>>& files) {
  if (streamed.empty()) throw std::invalid_argument("write_files_atomically: no streamed file");
  const std::string& dir = streamed.front()->dir();
  std::vector<Entry> entries;
  entries.reserve(streamed.size() + files.size());
  for (StreamedFile* f : streamed) {
    f->close();
    entries.push_back(Entry{f->name(), nullptr, f->temp_path()});
  }
  for (const auto& [name, text] : files) entries.push_back(Entry{name, &text, {}});
  commit_atomically(dir, entries, WriteMode{});
  for (StreamedFile* f : streamed) f->release();
}

void write_run_results(const std::string& dir, const Scenario& s, const record::FlightLog& log,
                       const Summary& summary, bool with_timing, bool with_log) {
  if (!with_log) {
    ensure_directory(dir);
    std::error_code ec;
    std::filesystem::remove(std::filesystem::path(dir) / "log.csv",
                            ec);  // never beside a new summary
    if (ec)
      throw OutputError(dir + "/log.csv: cannot remove the previous log (" + ec.message() + ")");
    write_files_atomically(dir, {{"scenario.yaml", emit_scenario(s)},
                                 {"summary.json", summary_json(summary, with_timing)}});
    return;
  }
  write_files_atomically(dir, {{"log.csv", record::log_csv(log)},
                               {"scenario.yaml", emit_scenario(s)},
                               {"summary.json", summary_json(summary, with_timing)}});
}

void write_run_results(StreamedLogFile& log, const Scenario& s, const Summary& summary,
                       bool with_timing) {
  write_files_atomically({&log}, {{"scenario.yaml", emit_scenario(s)},
                                  {"summary.json", summary_json(summary, with_timing)}});
}

}  // namespace supertwist::experiment
