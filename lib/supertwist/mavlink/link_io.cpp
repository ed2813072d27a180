#include "supertwist/mavlink/link_io.hpp"

#include <algorithm>
#include <cerrno>
#include <ctime>

namespace supertwist::mavlink {

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t MonotonicClock::now_ns() const noexcept { return monotonic_now_ns(); }

void sleep_until_monotonic_ns(std::int64_t t_ns,
                              const volatile std::sig_atomic_t* interrupt) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  // TIMER_ABSTIME: the deadline does not drift with the time spent in the loop body, and a wake-up
  // by a signal resumes towards the same deadline.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (interrupt != nullptr && *interrupt != 0) return;
  }
}

bool MemoryPacketIo::send(std::span<const std::uint8_t> datagram) noexcept {
  if (mute || peer_ == nullptr) return false;
  peer_->inbox_.push_back({std::vector<std::uint8_t>(datagram.begin(), datagram.end()), self_});
  return true;
}

UdpReceive MemoryPacketIo::poll(std::span<std::uint8_t> buffer) noexcept {
  UdpReceive r;
  if (inbox_.empty()) return r;
  const Datagram& d = inbox_.front();
  r.received = true;
  r.size = std::min(buffer.size(), d.bytes.size());
  r.truncated = d.bytes.size() > buffer.size();
  std::copy_n(d.bytes.begin(), r.size, buffer.begin());
  r.from = d.from;
  inbox_.pop_front();
  return r;
}

void MemoryPacketIo::inject(std::span<const std::uint8_t> bytes, const UdpAddress& from) {
  inbox_.push_back({std::vector<std::uint8_t>(bytes.begin(), bytes.end()), from});
}

}  // namespace supertwist::mavlink
