#include "supertwist/bridge/loop_timing.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace supertwist::bridge {

LoopTimer::LoopTimer(std::int64_t period_ns, std::size_t reserve_cycles) : period_ns_(period_ns) {
  lateness_ns_.reserve(reserve_cycles);
  jitter_ns_.reserve(reserve_cycles);
  work_ns_.reserve(reserve_cycles);
}

namespace {
std::int32_t clamp32(std::int64_t v) {
  return static_cast<std::int32_t>(std::clamp<std::int64_t>(
      v, std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()));
}
Scalar percentile_us(std::vector<std::int32_t> v, Scalar q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::min<Scalar>(
      static_cast<Scalar>(v.size() - 1), std::ceil(q * static_cast<Scalar>(v.size())) - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k] * 1e-3;
}
Scalar max_us(const std::vector<std::int32_t>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()) * 1e-3;
}
}  // namespace

void LoopTimer::record(std::int64_t deadline_ns, std::int64_t wake_ns,
                       std::int64_t end_ns) noexcept {
  if (lateness_ns_.size() < lateness_ns_.capacity()) {
    lateness_ns_.push_back(clamp32(wake_ns - deadline_ns));
    work_ns_.push_back(clamp32(end_ns - wake_ns));
    if (cycles_ > 0) jitter_ns_.push_back(clamp32(std::llabs(wake_ns - last_wake_ - period_ns_)));
  }
  if (cycles_ == 0) first_wake_ = wake_ns;
  if (end_ns > deadline_ns + period_ns_) ++misses_;
  last_wake_ = wake_ns;
  ++cycles_;
}

LoopTimingStats LoopTimer::stats() const {
  LoopTimingStats s;
  s.period_s = static_cast<Scalar>(period_ns_) * 1e-9;
  s.cycles = cycles_;
  s.mean_period_s = cycles_ > 1 ? static_cast<Scalar>(last_wake_ - first_wake_) * 1e-9 /
                                      static_cast<Scalar>(cycles_ - 1)
                                : 0.0;
  s.jitter_p50_us = percentile_us(jitter_ns_, 0.50);
  s.jitter_p99_us = percentile_us(jitter_ns_, 0.99);
  s.jitter_max_us = max_us(jitter_ns_);
  s.lateness_p50_us = percentile_us(lateness_ns_, 0.50);
  s.lateness_p99_us = percentile_us(lateness_ns_, 0.99);
  s.lateness_max_us = max_us(lateness_ns_);
  s.work_p99_us = percentile_us(work_ns_, 0.99);
  s.work_max_us = max_us(work_ns_);
  s.deadline_misses = misses_;
  return s;
}

}  // namespace supertwist::bridge
