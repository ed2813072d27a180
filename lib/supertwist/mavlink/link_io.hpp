// The two things a real-time MAVLink endpoint needs from the outside world, behind interfaces so
// that the bridge (bridge/offboard_bridge.hpp) and the simulated vehicle (sitl/sitl_vehicle.hpp)
// run the same code against real UDP and a monotonic clock, or against in-memory queues and a
// manual clock in tests.
//   Clock:    now_ns() on one monotonic time base [ns].
//   PacketIo: datagrams in and out, non-blocking; each received one carries its sender.
#pragma once

#include <chrono>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <vector>

#include "supertwist/mavlink/udp_link.hpp"

namespace supertwist::mavlink {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Monotonic time [ns].
  [[nodiscard]] virtual std::int64_t now_ns() const noexcept = 0;
};

/// CLOCK_MONOTONIC (system-wide, so two processes on one machine share the time base).
class MonotonicClock final : public Clock {
 public:
  [[nodiscard]] std::int64_t now_ns() const noexcept override;
};

/// A clock the test moves by hand.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t t0_ns = 1'000'000'000) noexcept : t_(t0_ns) {}
  [[nodiscard]] std::int64_t now_ns() const noexcept override { return t_; }
  void set(std::int64_t t_ns) noexcept { t_ = t_ns; }
  void advance(std::int64_t dt_ns) noexcept { t_ += dt_ns; }

 private:
  std::int64_t t_;
};

/// Sleeps until the absolute CLOCK_MONOTONIC time t_ns (clock_nanosleep TIMER_ABSTIME), resuming
/// after signals until the deadline or until `*interrupt` (if given) becomes true.
void sleep_until_monotonic_ns(std::int64_t t_ns,
                              const volatile std::sig_atomic_t* interrupt = nullptr) noexcept;

/// CLOCK_MONOTONIC now [ns] (MonotonicClock without the object).
[[nodiscard]] std::int64_t monotonic_now_ns() noexcept;

class PacketIo {
 public:
  virtual ~PacketIo() = default;
  /// Sends one datagram to the peer; false if it could not be sent (no peer, refused).
  virtual bool send(std::span<const std::uint8_t> datagram) noexcept = 0;
  /// Reads one waiting datagram into `buffer` without blocking; received false when there is
  /// none (an empty datagram is received with size 0).
  virtual UdpReceive poll(std::span<std::uint8_t> buffer) noexcept = 0;
  /// send() goes to `peer` from now on (a vehicle locked to its client); no-op where the peer is
  /// fixed by construction.
  virtual void set_peer(const UdpAddress& peer) noexcept { (void)peer; }
  /// send() has nowhere to go until set_peer() (no-op where the peer is fixed by construction).
  virtual void clear_peer() noexcept {}
};

/// PacketIo over a UdpLink (client or listener). recv with a zero timeout.
class UdpPacketIo final : public PacketIo {
 public:
  explicit UdpPacketIo(UdpLink link) noexcept : link_(std::move(link)) {}
  bool send(std::span<const std::uint8_t> datagram) noexcept override {
    return link_.send(datagram);
  }
  UdpReceive poll(std::span<std::uint8_t> buffer) noexcept override {
    return link_.recv(buffer, std::chrono::microseconds(0));
  }
  void set_peer(const UdpAddress& peer) noexcept override { link_.set_peer(peer); }
  void clear_peer() noexcept override { link_.clear_peer(); }
  [[nodiscard]] UdpLink& link() noexcept { return link_; }

 private:
  UdpLink link_;
};

/// One end of an in-memory datagram pipe (tests). make_memory_pipe() returns two connected ends;
/// each end sends from its own address, and a test can inject datagrams from any address.
class MemoryPacketIo final : public PacketIo {
 public:
  struct Datagram {
    std::vector<std::uint8_t> bytes;
    UdpAddress from;
  };
  MemoryPacketIo(UdpAddress self) : self_(self) {}
  bool send(std::span<const std::uint8_t> datagram) noexcept override;
  UdpReceive poll(std::span<std::uint8_t> buffer) noexcept override;
  /// Queues a datagram for this end, as if `from` had sent it.
  void inject(std::span<const std::uint8_t> bytes, const UdpAddress& from);
  /// Everything this end sent and the peer has not read (when there is no peer), oldest first.
  [[nodiscard]] std::deque<Datagram>& inbox() noexcept { return inbox_; }
  void connect(MemoryPacketIo* peer) noexcept { peer_ = peer; }
  /// Sends still go to the connected end; these record what the owner asked for.
  void set_peer(const UdpAddress& peer) noexcept override {
    locked_peer = peer;
    peer_locked = true;
  }
  void clear_peer() noexcept override { peer_locked = false; }
  bool peer_locked = false;
  UdpAddress locked_peer{};
  [[nodiscard]] const UdpAddress& address() const noexcept { return self_; }
  /// Drops what this end sends while true (a dead link).
  bool mute = false;

 private:
  UdpAddress self_;
  MemoryPacketIo* peer_ = nullptr;
  std::deque<Datagram> inbox_;
};

}  // namespace supertwist::mavlink
