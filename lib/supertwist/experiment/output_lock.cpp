#include "supertwist/experiment/output_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>
#include <utility>

#include "supertwist/experiment/results_writer.hpp"

namespace supertwist::experiment {

namespace {

std::string lock_path(const std::string& dir) { return dir + "/" + kLockFileName; }

int open_lock_file(const std::string& dir) {
  const std::string path = lock_path(dir);
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) {
    throw OutputError(path + ": cannot create the lock file of the output directory (" +
                      std::strerror(errno) + ")");
  }
  return fd;
}

[[noreturn]] void fail_busy(const std::string& dir) {
  throw OutputError(dir + ": is being written by another supertwist process (it holds " +
                    lock_path(dir) + "); wait for it to finish, or give another --out");
}

/// flock(2) without waiting: true if taken, false if another process holds a conflicting lock.
bool try_flock(int fd, int op, const std::string& dir) {
  for (;;) {
    if (::flock(fd, op | LOCK_NB) == 0) return true;
    if (errno == EINTR) continue;
    if (errno == EWOULDBLOCK) return false;
    throw OutputError(lock_path(dir) + ": cannot lock (" + std::strerror(errno) + ")");
  }
}

}  // namespace

OutputLock OutputLock::exclusive(const std::string& dir) {
  ensure_directory(dir);
  OutputLock lock(open_lock_file(dir));
  if (!try_flock(lock.fd_, LOCK_EX, dir)) fail_busy(dir);
  return lock;
}

OutputLock OutputLock::campaign(const std::string& dir, const std::function<void()>& prepare,
                                double wait_s) {
  ensure_directory(dir);
  OutputLock lock(open_lock_file(dir));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  for (;;) {
    if (try_flock(lock.fd_, LOCK_EX, dir)) {
      prepare();  // alone: check campaign.txt, or record it in an empty directory
      // Shared from now on. Linux converts a flock lock by dropping it first: another process of
      // the same campaign may take it exclusively meanwhile, and this one then waits for it.
      while (::flock(lock.fd_, LOCK_SH) != 0) {
        if (errno != EINTR)
          throw OutputError(lock_path(dir) + ": cannot lock (" + std::strerror(errno) + ")");
      }
      return lock;
    }
    if (try_flock(lock.fd_, LOCK_SH, dir)) {
      // Others of a campaign hold it shared: whoever took it first recorded campaign.txt.
      std::error_code ec;
      if (std::filesystem::exists(dir + "/campaign.txt", ec)) {
        prepare();
        return lock;
      }
      ::flock(lock.fd_, LOCK_UN);  // a reader (plot) holds it: wait for it to record nothing
    }
    if (std::chrono::steady_clock::now() >= deadline) fail_busy(dir);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

OutputLock OutputLock::reader(const std::string& dir) {
  const std::string path = lock_path(dir);
  int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return OutputLock(-1);  // not ours to write, and no writer of ours has been here
  OutputLock lock(fd);
  if (!try_flock(lock.fd_, LOCK_SH, dir)) fail_busy(dir);
  return lock;
}

OutputLock::OutputLock(OutputLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}

OutputLock& OutputLock::operator=(OutputLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
  }
  return *this;
}

OutputLock::~OutputLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the lock
}

}  // namespace supertwist::experiment
