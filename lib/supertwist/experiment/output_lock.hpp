// The lock of an output directory: DIR/.supertwist.lock, an advisory flock(2) lock held for as long
// as a command writes into DIR, so that two commands never write one directory at once (two `run`s
// into one --out left the summary of one beside the log of the other; two campaigns started in one
// empty directory both passed the "different campaign" check and interleaved their runs).
//
// A writer takes the lock exclusively and fails at once, naming DIR, when anyone holds it. The
// shards of one campaign (`sweep --shard`, MPI ranks on a shared disk) may write one directory
// together: they hold it shared once DIR/campaign.txt records their campaign (campaign_lock()).
// The lock file is empty and stays in DIR (removing it would let a third writer lock a new file
// while the second still holds the old one); the kernel drops the lock when its holder exits,
// however it exits. The descriptor is not inherited by child processes.
#pragma once

#include <functional>
#include <string>

namespace supertwist::experiment {

/// The lock file's name in an output directory.
inline constexpr const char* kLockFileName = ".supertwist.lock";

class OutputLock {
 public:
  /// Creates DIR if needed (OutputError if it cannot) and locks it exclusively, without waiting:
  /// OutputError "DIR: is being written by another supertwist process (...)" if it is held.
  static OutputLock exclusive(const std::string& dir);

  /// For a campaign directory: takes the lock exclusively to run `prepare` (which checks or records
  /// DIR/campaign.txt and throws if DIR holds another campaign), then holds it shared, so that
  /// other processes of the same campaign may join while any other writer is refused. A process
  /// that finds the lock shared runs `prepare` under the shared lock (campaign.txt is then
  /// there); one that finds it held exclusively retries for up to `wait_s` (a campaign being
  /// prepared), then fails as exclusive() does.
  static OutputLock campaign(const std::string& dir, const std::function<void()>& prepare,
                             double wait_s = 2.0);

  /// For reading DIR and writing beside it (plot): a shared lock if DIR is writable; none (and no
  /// lock file created) if the lock file cannot be created there. Fails as exclusive() does if a
  /// writer holds DIR.
  static OutputLock reader(const std::string& dir);

  OutputLock(OutputLock&& o) noexcept;
  OutputLock& operator=(OutputLock&& o) noexcept;
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  ~OutputLock();

  /// True if a lock is held (reader() may hold none).
  [[nodiscard]] bool held() const noexcept { return fd_ >= 0; }

 private:
  explicit OutputLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace supertwist::experiment
