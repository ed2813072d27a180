#include "supertwist/mavlink/time_sync.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace supertwist::mavlink {
namespace {
constexpr Scalar kNaN = std::numeric_limits<Scalar>::quiet_NaN();
Scalar lerp(Scalar a, Scalar b, Scalar u) noexcept { return a + (b - a) * u; }
}  // namespace

void TimeSyncParams::validate() const {
  auto req = [](bool ok, const char* what, Scalar v, const char* range) {
    if (!ok) {
      throw std::invalid_argument(std::string("timesync ") + what + " = " + std::to_string(v) +
                                  " out of range " + range);
    }
  };
  req(request_period_s > 0 && request_period_s <= 10, "request_period", request_period_s,
      "(0, 10] s");
  req(max_rtt_s > 0 && max_rtt_s <= 10, "max_rtt", max_rtt_s, "(0, 10] s");
  req(rtt_excess_s > 0 && rtt_excess_s <= 10, "rtt_excess", rtt_excess_s, "(0, 10] s");
  req(max_deviation_s > 0 && max_deviation_s <= 10, "max_deviation", max_deviation_s, "(0, 10] s");
  req(max_consecutive_outliers >= 1, "max_consecutive_outliers", max_consecutive_outliers, ">= 1");
  req(usable_after_samples >= 1, "usable_after_samples", usable_after_samples, ">= 1");
  req(convergence_samples >= 1, "convergence_samples", convergence_samples, ">= 1");
  req(alpha_initial > 0 && alpha_initial <= 1, "alpha_initial", alpha_initial, "(0, 1]");
  req(alpha_final > 0 && alpha_final <= 1, "alpha_final", alpha_final, "(0, 1]");
  req(rtt_filter > 0 && rtt_filter <= 1, "rtt_filter", rtt_filter, "(0, 1]");
}

TimeSync::TimeSync(const TimeSyncParams& p, std::uint8_t own_sysid)
    : p_(p), own_sysid_(own_sysid), rtt_s_(kNaN), min_rtt_s_(kNaN), last_rtt_s_(kNaN) {
  p_.validate();
  pending_.fill(std::numeric_limits<std::int64_t>::min());
}

void TimeSync::reset() noexcept {
  filtered_ = 0;
  consecutive_outliers_ = 0;
  consecutive_slow_ = 0;
  offset_ = 0.0;
  drift_ = 0.0;
  last_sample_ns_ = 0;
  rtt_s_ = min_rtt_s_ = last_rtt_s_ = kNaN;
}

bool TimeSync::request_due(std::int64_t now_ns) const noexcept {
  return !requested_ ||
         static_cast<Scalar>(now_ns - last_request_ns_) * 1e-9 >= p_.request_period_s;
}

Timesync TimeSync::make_request(std::int64_t now_ns, std::uint8_t target_system,
                                std::uint8_t target_component) noexcept {
  requested_ = true;
  last_request_ns_ = now_ns;
  pending_[next_pending_] = now_ns;
  next_pending_ = (next_pending_ + 1) % kPending;
  ++stats_.requests_sent;
  Timesync m;
  m.tc1 = 0;
  m.ts1 = now_ns;
  m.target_system = target_system;
  m.target_component = target_component;
  return m;
}

std::optional<Timesync> TimeSync::handle(const Timesync& m, std::uint8_t sysid, std::uint8_t compid,
                                         std::int64_t rx_ns, std::int64_t now_ns) noexcept {
  if (m.target_system != 0 && own_sysid_ != 0 && m.target_system != own_sysid_) {
    ++stats_.foreign;
    return std::nullopt;
  }
  if (m.tc1 == 0) {  // the peer asks: answer with our time, its stamp echoed
    ++stats_.requests_answered;
    Timesync a;
    a.tc1 = now_ns;
    a.ts1 = m.ts1;
    a.target_system = sysid;
    a.target_component = compid;
    return a;
  }
  constexpr std::int64_t kFree = std::numeric_limits<std::int64_t>::min();  // an empty slot
  const auto mine =
      m.ts1 == kFree ? pending_.end() : std::find(pending_.begin(), pending_.end(), m.ts1);
  if (m.tc1 < 0 || mine == pending_.end() || m.ts1 > rx_ns) {
    ++stats_.unmatched;
    return std::nullopt;
  }
  *mine = kFree;  // one answer per request
  ++stats_.answers;
  const Scalar rtt = static_cast<Scalar>(rx_ns - m.ts1) * 1e-9;
  last_rtt_s_ = rtt;
  if (!(rtt >= 0.0 && rtt <= p_.max_rtt_s)) {
    ++stats_.rejected_rtt;
    return std::nullopt;
  }
  if (std::isfinite(min_rtt_s_) && rtt > min_rtt_s_ + p_.rtt_excess_s) {
    ++stats_.rejected_rtt;
    // The link got slower for good (a new route): after a run of such answers, the shortest
    // round trip starts again from this one.
    if (++consecutive_slow_ < kSlowRunToRestartMin) return std::nullopt;
    min_rtt_s_ = rtt;
  }
  consecutive_slow_ = 0;
  min_rtt_s_ = std::isfinite(min_rtt_s_) ? std::min(min_rtt_s_, rtt) : rtt;
  rtt_s_ = std::isfinite(rtt_s_) ? lerp(rtt_s_, rtt, p_.rtt_filter) : rtt;
  // (ts1 + rx) / 2 - tc1, without overflowing: ts1 + (rx - ts1) / 2 - tc1.
  const Scalar offset =
      static_cast<Scalar>(m.ts1 - m.tc1) + 0.5 * static_cast<Scalar>(rx_ns - m.ts1);
  add_sample(offset, rx_ns);
  return std::nullopt;
}

void TimeSync::add_sample(Scalar offset_ns, std::int64_t t_ns) noexcept {
  if (filtered_ == 0) {
    offset_ = offset_ns;
    drift_ = 0.0;
  } else {
    const Scalar dt = static_cast<Scalar>(t_ns - last_sample_ns_);
    const Scalar predicted = offset_ + drift_ * dt;
    const Scalar r = offset_ns - predicted;
    if (std::abs(r) > p_.max_deviation_s * 1e9) {
      ++stats_.outliers;
      if (++consecutive_outliers_ >= p_.max_consecutive_outliers) {
        ++stats_.resets;
        const Scalar keep_min = min_rtt_s_;
        reset();
        min_rtt_s_ = keep_min;
        offset_ = offset_ns;
        filtered_ = 1;
        last_sample_ns_ = t_ns;
        ++stats_.samples;
      }
      return;
    }
    const Scalar u = std::min<Scalar>(1.0, static_cast<Scalar>(filtered_) / p_.convergence_samples);
    const Scalar alpha = lerp(p_.alpha_initial, p_.alpha_final, u);
    const Scalar beta = 2.0 * (2.0 - alpha) - 4.0 * std::sqrt(1.0 - alpha);  // critically damped
    offset_ = predicted + alpha * r;
    if (dt > 0) drift_ += beta * r / dt;
  }
  consecutive_outliers_ = 0;
  last_sample_ns_ = t_ns;
  ++filtered_;
  ++stats_.samples;
}

std::int64_t TimeSync::offset_ns() const noexcept { return std::llround(offset_); }

std::int64_t TimeSync::local_from_remote_ns(std::int64_t remote_ns) const noexcept {
  // The offset at the sample's time: the filter's offset moved by the drift since the filter's
  // last sample (its time taken as ours: remote + offset).
  const Scalar t_local = static_cast<Scalar>(remote_ns) + offset_;
  const Scalar since = t_local - static_cast<Scalar>(last_sample_ns_);
  return std::llround(t_local + drift_ * since);
}

}  // namespace supertwist::mavlink
