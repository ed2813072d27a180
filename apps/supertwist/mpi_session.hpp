// MPI for `supertwist sweep` under mpirun (build option SUPERTWIST_WITH_MPI). MPI is initialised
// only when the process was started by an MPI launcher (its environment says so), so the same
// binary runs as a plain program everywhere else.
#pragma once

#include <string>
#include <vector>

namespace supertwist::cli {

class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  [[nodiscard]] int rank() const noexcept { return rank_; }
  [[nodiscard]] int size() const noexcept { return size_; }
  [[nodiscard]] bool active() const noexcept { return active_; }
  /// Concatenation, in rank order, of every rank's text at rank 0 (empty elsewhere).
  [[nodiscard]] std::string gather_text(const std::string& mine) const;
  /// Logical AND of every rank's flag, known to all ranks.
  [[nodiscard]] bool all(bool mine) const;
  /// Whether this binary was built with MPI.
  static bool available() noexcept;

 private:
  bool active_ = false;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace supertwist::cli
