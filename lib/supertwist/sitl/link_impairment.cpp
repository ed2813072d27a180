#include "supertwist/sitl/link_impairment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace supertwist::sitl {

using namespace mavlink;  // the MAVLink vocabulary: messages, constants, codec, PacketIo, Clock

namespace {

void require_range(double v, double lo, double hi, const char* name) {
  if (!(std::isfinite(v) && v >= lo && v <= hi)) {
    throw std::invalid_argument(std::string(name) + " = " + std::to_string(v) + " is outside [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

std::int64_t to_ns(double s) noexcept { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

void ImpairmentParams::validate() const {
  require_range(drop, 0.0, 1.0, "drop");
  require_range(duplicate, 0.0, 1.0, "duplicate");
  require_range(delay_s, 0.0, 10.0, "delay");
  require_range(jitter_s, 0.0, 10.0, "delay jitter");
  require_range(reorder, 0.0, 1.0, "reorder");
  require_range(reorder_hold_s, 1e-6, 10.0, "reorder hold");
  require_range(garbage_rate_hz, 0.0, 100000.0, "garbage rate");
  if (garbage_bytes < 1 || garbage_bytes > LinkImpairment::kMaxDatagram) {
    throw std::invalid_argument("garbage bytes = " + std::to_string(garbage_bytes) +
                                " is outside [1, " + std::to_string(LinkImpairment::kMaxDatagram) +
                                "]");
  }
}

// ---- LinkImpairment ----

LinkImpairment::LinkImpairment(const ImpairmentParams& p)
    : p_(p), rng_(p.seed), slots_(kQueueCapacity), free_(kQueueCapacity), heap_(kQueueCapacity) {
  p_.validate();
  for (std::size_t i = 0; i < kQueueCapacity; ++i)
    free_[i] = static_cast<std::uint16_t>(kQueueCapacity - 1 - i);
  free_size_ = kQueueCapacity;
}

bool LinkImpairment::before(std::uint16_t a, std::uint16_t b) const noexcept {
  const Slot& x = slots_[a];
  const Slot& y = slots_[b];
  return x.release_ns != y.release_ns ? x.release_ns < y.release_ns : x.order < y.order;
}

void LinkImpairment::sift_up(std::size_t i) noexcept {
  while (i > 0) {
    const std::size_t parent = (i - 1) / 2;
    if (!before(heap_[i], heap_[parent])) break;
    std::swap(heap_[i], heap_[parent]);
    i = parent;
  }
}

void LinkImpairment::sift_down(std::size_t i) noexcept {
  for (;;) {
    const std::size_t l = 2 * i + 1, r = l + 1;
    std::size_t m = i;
    if (l < heap_size_ && before(heap_[l], heap_[m])) m = l;
    if (r < heap_size_ && before(heap_[r], heap_[m])) m = r;
    if (m == i) return;
    std::swap(heap_[i], heap_[m]);
    i = m;
  }
}

bool LinkImpairment::enqueue(std::span<const std::uint8_t> d, const UdpAddress& from,
                             std::int64_t release_ns) noexcept {
  if (free_size_ == 0) {
    ++stats_.overflow;
    return false;
  }
  const std::uint16_t idx = free_[--free_size_];
  Slot& s = slots_[idx];
  s.release_ns = release_ns;
  s.order = order_++;
  s.from = from;
  s.size = static_cast<std::uint16_t>(d.size());
  std::copy(d.begin(), d.end(), s.bytes.begin());
  heap_[heap_size_] = idx;
  sift_up(heap_size_++);
  stats_.max_queued = std::max<std::uint64_t>(stats_.max_queued, heap_size_);
  return true;
}

bool LinkImpairment::submit(std::span<const std::uint8_t> datagram, const UdpAddress& from,
                            std::int64_t now_ns) noexcept {
  ++stats_.offered;
  // Always four draws per datagram: the decisions for the k-th datagram depend on the seed and k
  // only, not on the rates or on earlier outcomes.
  const double u_drop = rng_.uniform();
  const double u_dup = rng_.uniform();
  const double u_jitter = rng_.uniform();
  const double u_reorder = rng_.uniform();
  if (datagram.size() > kMaxDatagram) {
    ++stats_.oversize;
    return false;
  }
  if (u_drop < p_.drop) {
    ++stats_.dropped;
    return true;
  }
  const double d = std::max(0.0, p_.delay_s + p_.jitter_s * (2.0 * u_jitter - 1.0));
  std::int64_t release = now_ns + to_ns(d);
  if (u_reorder < p_.reorder) {
    release += to_ns(p_.reorder_hold_s);  // held back: does not move the in-order bound
    ++stats_.reordered;
  } else {
    release = std::max(release, last_in_order_release_ns_);  // never overtakes an in-order one
    last_in_order_release_ns_ = release;
  }
  const int copies = u_dup < p_.duplicate ? 2 : 1;
  for (int c = 0; c < copies; ++c) {
    if (!enqueue(datagram, from, release)) break;
    if (c == 1) ++stats_.duplicated;
    if (release > now_ns) ++stats_.delayed;
  }
  return true;
}

std::int64_t LinkImpairment::next_release_ns() const noexcept {
  return heap_size_ == 0 ? std::numeric_limits<std::int64_t>::max() : slots_[heap_[0]].release_ns;
}

std::size_t LinkImpairment::pop_due(std::int64_t now_ns, std::span<std::uint8_t> out,
                                    UdpAddress& from) noexcept {
  if (heap_size_ == 0 || slots_[heap_[0]].release_ns > now_ns) return 0;
  const std::uint16_t idx = heap_[0];
  heap_[0] = heap_[--heap_size_];
  if (heap_size_ > 0) sift_down(0);
  const Slot& s = slots_[idx];
  const std::size_t n = std::min<std::size_t>(s.size, out.size());
  std::copy_n(s.bytes.begin(), n, out.begin());
  from = s.from;
  free_[free_size_++] = idx;
  ++stats_.released;
  return n;
}

// ---- ImpairedPacketIo ----

ImpairedPacketIo::ImpairedPacketIo(PacketIo& inner, const Clock& clock,
                                   const ImpairmentParams& outgoing,
                                   const ImpairmentParams* incoming)
    : inner_(&inner),
      clock_(&clock),
      out_(outgoing),
      // The incoming side gets its own stream (seed + 1): its decisions do not depend on how many
      // datagrams went out.
      in_([&] {
        ImpairmentParams q = incoming != nullptr ? *incoming : ImpairmentParams{};
        if (incoming == nullptr) q.seed = outgoing.seed;
        q.seed += 1;
        return q;
      }()),
      in_enabled_(incoming != nullptr),
      garbage_rng_(outgoing.seed ^ 0x9e3779b97f4a7c15ULL) {}

void ImpairedPacketIo::flush_outgoing(std::int64_t now) noexcept {
  UdpAddress from;
  for (std::size_t n = out_.pop_due(now, buf_, from); n > 0; n = out_.pop_due(now, buf_, from)) {
    if (!inner_->send(std::span<const std::uint8_t>(buf_.data(), n))) ++send_failures_;
  }
}

bool ImpairedPacketIo::send(std::span<const std::uint8_t> datagram) noexcept {
  const std::int64_t now = clock_->now_ns();
  if (datagram.size() <= last_real_.size()) {
    std::copy(datagram.begin(), datagram.end(), last_real_.begin());
    last_real_size_ = datagram.size();
  }
  if (!out_.submit(datagram, UdpAddress{}, now)) {  // oversize: on at once
    const bool ok = inner_->send(datagram);
    if (!ok) ++send_failures_;
    return ok;
  }
  flush_outgoing(now);
  return true;
}

UdpReceive ImpairedPacketIo::poll(std::span<std::uint8_t> buffer) noexcept {
  if (!in_enabled_) return inner_->poll(buffer);
  const std::int64_t now = clock_->now_ns();
  // Move what has arrived into the incoming queue (bounded, like any receive loop).
  for (int guard = 0; guard < 256; ++guard) {
    const UdpReceive r = inner_->poll(rx_);
    if (!r.received) break;
    if (r.size == 0) return r;  // an empty datagram: on at once, for the vehicle to count
    if (r.truncated ||
        !in_.submit(std::span<const std::uint8_t>(rx_.data(), r.size), r.from, now)) {
      // Too long to queue: on undelayed.
      UdpReceive pass = r;
      pass.size = std::min(buffer.size(), r.size);
      pass.truncated = r.truncated || r.size > buffer.size();
      std::copy_n(rx_.begin(), pass.size, buffer.begin());
      return pass;
    }
  }
  UdpReceive out;
  out.size = in_.pop_due(now, buffer, out.from);
  out.received = out.size > 0;
  return out;
}

void ImpairedPacketIo::send_garbage() noexcept {
  std::size_t n = 0;
  const double kind = garbage_rng_.uniform();
  if (last_real_size_ > 11 && kind < 1.0 / 3.0) {  // corrupted: one bit flipped after the header
    n = last_real_size_;
    std::copy_n(last_real_.begin(), n, garbage_.begin());
    const std::size_t at = 10 + static_cast<std::size_t>(garbage_rng_.bits() % (n - 10));
    garbage_[at] ^= static_cast<std::uint8_t>(1U << (garbage_rng_.bits() % 8));
  } else if (last_real_size_ > 11 && kind < 2.0 / 3.0) {  // truncated: the first half
    n = last_real_size_ / 2;
    std::copy_n(last_real_.begin(), n, garbage_.begin());
  } else {  // random bytes
    n = out_.params().garbage_bytes;
    for (std::size_t i = 0; i < n; ++i)
      garbage_[i] = static_cast<std::uint8_t>(garbage_rng_.bits());
    if (garbage_rng_.uniform() < 0.5) garbage_[0] = 0xFD;
  }
  if (inner_->send(std::span<const std::uint8_t>(garbage_.data(), n))) {
    ++garbage_stats_.garbage_sent;
    garbage_stats_.garbage_bytes += n;
  } else {
    ++garbage_stats_.garbage_skipped;
  }
}

void ImpairedPacketIo::service() noexcept {
  const std::int64_t now = clock_->now_ns();
  flush_outgoing(now);
  const double rate = out_.params().garbage_rate_hz;
  if (rate <= 0) return;
  if (garbage_t0_ns_ < 0) garbage_t0_ns_ = now;
  const auto due =
      static_cast<std::uint64_t>(static_cast<double>(now - garbage_t0_ns_) * 1e-9 * rate);
  constexpr std::uint64_t kMaxBurst = 64;  // a stalled loop skips garbage rather than bursting
  if (due > garbage_due_sent_ + kMaxBurst) {
    garbage_stats_.garbage_skipped += due - garbage_due_sent_ - kMaxBurst;
    garbage_due_sent_ = due - kMaxBurst;
  }
  for (; garbage_due_sent_ < due; ++garbage_due_sent_) send_garbage();
}

}  // namespace supertwist::sitl
