// Timing statistics of a periodic real-time loop on absolute deadlines: for each cycle k the
// deadline d_k = d_0 + k T, the wake-up time w_k and the end of the cycle's work e_k [ns].
//   lateness   w_k - d_k                    (how late the loop woke)
//   jitter     |(w_k - w_k-1) - T|          (period error between consecutive wake-ups)
//   miss       e_k > d_k+1                  (the work overran into the next period)
// Storage is reserved up front; record() does not allocate until the reserve is used up.
#pragma once

#include <cstdint>
#include <vector>

#include "supertwist/math/types.hpp"

namespace supertwist::bridge {

struct LoopTimingStats {
  Scalar period_s = 0.0;  ///< Nominal period T [s].
  std::uint64_t cycles = 0;
  Scalar mean_period_s = 0.0;  ///< Mean measured period [s].
  Scalar jitter_p50_us = 0.0, jitter_p99_us = 0.0, jitter_max_us = 0.0;
  Scalar lateness_p50_us = 0.0, lateness_p99_us = 0.0, lateness_max_us = 0.0;
  Scalar work_p99_us = 0.0, work_max_us = 0.0;  ///< e_k - w_k.
  std::uint64_t deadline_misses = 0;
};

class LoopTimer {
 public:
  LoopTimer(std::int64_t period_ns, std::size_t reserve_cycles);
  void record(std::int64_t deadline_ns, std::int64_t wake_ns, std::int64_t end_ns) noexcept;
  /// Percentiles by nearest rank over every recorded cycle.
  [[nodiscard]] LoopTimingStats stats() const;
  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }

 private:
  std::int64_t period_ns_;
  std::vector<std::int32_t> lateness_ns_, jitter_ns_, work_ns_;
  std::int64_t first_wake_ = 0, last_wake_ = 0;
  std::uint64_t cycles_ = 0, misses_ = 0;
};

}  // namespace supertwist::bridge
