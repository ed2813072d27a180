// A bad network between `sitl` and `fly`: datagrams dropped, duplicated, delayed (fixed
// extra delay + jitter) and reordered at set rates, plus a flood of garbage datagrams, all driven
// by one seeded generator so that a run is reproducible.
//
//   LinkImpairment   the model, without I/O: submit() a datagram at time t, pop_due() the ones
//                    whose release time has come, in release order.
//   ImpairedPacketIo a PacketIo decorator (what `sitl` uses): send() goes through an outgoing
//                    LinkImpairment, poll() optionally through an incoming one; service() (once a
//                    loop cycle) releases what is due and sends the garbage flood.
//
// Per datagram, in this order, with independent uniform draws u in [0, 1) (always four, whatever
// the rates, so a seed gives the same decisions for the same packet sequence):
//   drop       u < drop                    -> counted, gone.
//   duplicate  u < duplicate               -> a second copy, released right after the first.
//   delay      d = delay + jitter * (2u - 1), clamped to >= 0 (uniform jitter, ±jitter).
//   reorder    u < reorder                 -> held reorder_hold longer, so later datagrams
//                                             overtake it.
// Order: datagrams that are not reordered never overtake each other (a release time is never
// earlier than the previous in-order one), so with reorder = 0 the order is preserved whatever the
// jitter; equal release times leave in submission order.
//
// No allocation per datagram: the delay queue is a fixed pool of kQueueCapacity slots of
// kMaxDatagram bytes (allocated once, in the constructor) ordered by a binary heap of slot
// indices. A datagram that finds the pool full is counted in `overflow` and dropped (so is a
// duplicate that finds it full); a datagram longer than kMaxDatagram (MAVLink v2 frames are at
// most 280 bytes) is counted in `oversize` and passed through undelayed. Capacity 256 holds e.g.
// 2 s of `sitl`'s ~125 datagrams/s, far beyond any delay used here.
//
// Garbage flood (ImpairedPacketIo::service): garbage_rate_hz datagrams a second, sent through the
// inner PacketIo (so from the vehicle's own address, to its peer: they reach the bridge's parser,
// not its address filter), cycling at random between three kinds:
//   random bytes   garbage_bytes random bytes (half of them starting with the v2 magic 0xFD);
//   corrupted      a copy of the latest real datagram with one bit flipped after the 10-byte
//                  header (payload or checksum: a single-bit error the CRC always detects);
//   truncated      the first half of the latest real datagram.
// None of them can decode as a valid frame (see above), so the bridge must count and drop them.
#pragma once

#include <array>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "supertwist/mavlink/link_io.hpp"

namespace supertwist::sitl {

struct ImpairmentParams {
  double drop = 0.0;             ///< Probability a datagram is dropped, [0, 1].
  double duplicate = 0.0;        ///< Probability a datagram is sent twice, [0, 1].
  double delay_s = 0.0;          ///< Fixed extra delay [s], [0, 10].
  double jitter_s = 0.0;         ///< Uniform jitter ±jitter_s [s], [0, 10].
  double reorder = 0.0;          ///< Probability a datagram is held back, [0, 1].
  double reorder_hold_s = 0.02;  ///< How long a reordered datagram is held [s], (0, 10].
  std::uint64_t seed = 1;
  double garbage_rate_hz = 0.0;  ///< Garbage datagrams a second, [0, 100000].
  std::size_t garbage_bytes =
      64;  ///< Length of a random-bytes garbage datagram, [1, kMaxDatagram].
  /// Throws std::invalid_argument naming the field and its range.
  void validate() const;
  /// True if any datagram can be changed (the garbage flood aside).
  [[nodiscard]] bool impairs() const noexcept {
    return drop > 0 || duplicate > 0 || delay_s > 0 || jitter_s > 0 || reorder > 0;
  }
};

struct ImpairmentStats {
  std::uint64_t offered = 0;          ///< Datagrams submitted.
  std::uint64_t dropped = 0;          ///< By the drop rate.
  std::uint64_t duplicated = 0;       ///< Extra copies queued.
  std::uint64_t delayed = 0;          ///< Copies queued with a delay > 0.
  std::uint64_t reordered = 0;        ///< Copies held back by reorder_hold.
  std::uint64_t overflow = 0;         ///< Copies dropped because the queue was full.
  std::uint64_t oversize = 0;         ///< Longer than kMaxDatagram: passed through undelayed.
  std::uint64_t released = 0;         ///< Copies handed on by pop_due.
  std::uint64_t max_queued = 0;       ///< Deepest the queue has been.
  std::uint64_t garbage_sent = 0;     ///< Garbage datagrams sent (ImpairedPacketIo only).
  std::uint64_t garbage_bytes = 0;    ///< Their bytes.
  std::uint64_t garbage_skipped = 0;  ///< Not sent: the loop fell behind by > 64 or no peer yet.
};

/// A reproducible generator of uniform doubles in [0, 1) (std::mt19937_64, whose sequence the
/// standard fixes; the conversion is ours, so it is the same with every standard library).
class ImpairmentRng {
 public:
  explicit ImpairmentRng(std::uint64_t seed) noexcept : g_(seed) {}
  double uniform() noexcept { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  std::uint64_t bits() noexcept { return g_(); }

 private:
  std::mt19937_64 g_;
};

class LinkImpairment {
 public:
  static constexpr std::size_t kQueueCapacity = 256;
  static constexpr std::size_t kMaxDatagram = 512;

  explicit LinkImpairment(const ImpairmentParams& p);

  /// Offers one datagram at now_ns (from: its sender, kept for incoming datagrams). False (and
  /// counted in `oversize`) if it is longer than kMaxDatagram: the caller passes it on undelayed.
  bool submit(std::span<const std::uint8_t> datagram, const mavlink::UdpAddress& from,
              std::int64_t now_ns) noexcept;
  /// Moves the earliest datagram due at now_ns into `out` (which must hold kMaxDatagram bytes)
  /// and returns its size; 0 if none is due.
  std::size_t pop_due(std::int64_t now_ns, std::span<std::uint8_t> out,
                      mavlink::UdpAddress& from) noexcept;
  /// Release time of the earliest queued datagram, or INT64_MAX when empty.
  [[nodiscard]] std::int64_t next_release_ns() const noexcept;
  [[nodiscard]] std::size_t queued() const noexcept { return heap_size_; }
  [[nodiscard]] const ImpairmentStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const ImpairmentParams& params() const noexcept { return p_; }
  [[nodiscard]] ImpairmentRng& rng() noexcept { return rng_; }

 private:
  struct Slot {
    std::int64_t release_ns = 0;
    std::uint64_t order = 0;  ///< Submission order: breaks ties between equal release times.
    mavlink::UdpAddress from{};
    std::uint16_t size = 0;
    std::array<std::uint8_t, kMaxDatagram> bytes{};
  };
  bool enqueue(std::span<const std::uint8_t> d, const mavlink::UdpAddress& from,
               std::int64_t release_ns) noexcept;
  [[nodiscard]] bool before(std::uint16_t a, std::uint16_t b) const noexcept;
  void sift_up(std::size_t i) noexcept;
  void sift_down(std::size_t i) noexcept;

  ImpairmentParams p_;
  ImpairmentRng rng_;
  std::vector<Slot> slots_;          // kQueueCapacity, allocated once
  std::vector<std::uint16_t> free_;  // free slot indices (a stack)
  std::vector<std::uint16_t> heap_;  // min-heap of queued slot indices
  std::size_t heap_size_ = 0;
  std::size_t free_size_ = 0;
  std::uint64_t order_ = 0;
  std::int64_t last_in_order_release_ns_ = INT64_MIN;
  ImpairmentStats stats_{};
};

/// A PacketIo that impairs what it sends (and, if `incoming` is given, what it receives) and can
/// flood its peer with garbage. `inner` and `clock` must outlive it.
class ImpairedPacketIo final : public mavlink::PacketIo {
 public:
  ImpairedPacketIo(mavlink::PacketIo& inner, const mavlink::Clock& clock,
                   const ImpairmentParams& outgoing, const ImpairmentParams* incoming = nullptr);
  /// Queues the datagram in the outgoing impairment, then sends whatever is due now. True: the
  /// network took it (it may still be dropped, as on a real lossy link).
  bool send(std::span<const std::uint8_t> datagram) noexcept override;
  /// Incoming impaired: reads what the inner PacketIo has into the incoming queue, then returns
  /// the earliest due datagram. Otherwise the inner poll().
  mavlink::UdpReceive poll(std::span<std::uint8_t> buffer) noexcept override;
  /// To the inner PacketIo (delayed datagrams go to the peer of the moment they are released).
  void set_peer(const mavlink::UdpAddress& peer) noexcept override { inner_->set_peer(peer); }
  void clear_peer() noexcept override { inner_->clear_peer(); }
  /// Once a loop cycle: sends the outgoing datagrams that are due and the garbage due by now.
  void service() noexcept;

  [[nodiscard]] const LinkImpairment& outgoing() const noexcept { return out_; }
  [[nodiscard]] const LinkImpairment* incoming() const noexcept {
    return in_enabled_ ? &in_ : nullptr;
  }
  /// Garbage counters (garbage_sent, garbage_bytes; the rest zero).
  [[nodiscard]] const ImpairmentStats& garbage_stats() const noexcept { return garbage_stats_; }
  /// Outgoing datagrams the inner PacketIo refused (e.g. no peer yet).
  [[nodiscard]] std::uint64_t send_failures() const noexcept { return send_failures_; }

 private:
  void flush_outgoing(std::int64_t now) noexcept;
  void send_garbage() noexcept;

  mavlink::PacketIo* inner_;
  const mavlink::Clock* clock_;
  LinkImpairment out_;
  LinkImpairment in_;
  bool in_enabled_ = false;
  std::array<std::uint8_t, LinkImpairment::kMaxDatagram> buf_{};
  std::array<std::uint8_t, 2048> rx_{};
  // The latest real outgoing datagram, the model of the corrupted and truncated garbage.
  std::array<std::uint8_t, LinkImpairment::kMaxDatagram> last_real_{};
  std::size_t last_real_size_ = 0;
  std::array<std::uint8_t, LinkImpairment::kMaxDatagram> garbage_{};
  ImpairmentRng garbage_rng_;
  std::int64_t garbage_t0_ns_ = -1;
  std::uint64_t garbage_due_sent_ = 0;  // garbage datagrams attempted since garbage_t0_ns_
  std::uint64_t send_failures_ = 0;
  ImpairmentStats garbage_stats_{};
};

}  // namespace supertwist::sitl
