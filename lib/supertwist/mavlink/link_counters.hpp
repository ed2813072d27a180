// What a MAVLink endpoint counts of what it receives (fly's bridge and sitl's vehicle both): every
// datagram, the frames it accepts, and each kind of datagram or frame it rejects, so that nothing
// an attacker or a broken link sends goes unseen. Written to fly's summary (`fly.link`) and sitl's
// exit "link" event under the names of for_each(), followed by each end's own counters.
#pragma once

#include <cstdint>

#include "supertwist/mavlink/udp_link.hpp"

namespace supertwist::mavlink {

struct LinkCounters {
  std::uint64_t datagrams = 0;  ///< Every datagram read, empty ones included.
  std::uint64_t frames = 0;     ///< Valid frames from the peer (or that locked it).
  std::uint64_t empty = 0;      ///< Zero-length datagrams (from anyone).
  std::uint64_t oversize = 0;   ///< Datagrams longer than the receive buffer (from anyone).
  std::uint64_t malformed = 0;  ///< Parser rejects (CRC, unknown id, v1, signed without a key).
  // With a signing key: well-formed frames rejected as unsigned, badly signed, replayed or stale.
  std::uint64_t unsigned_frames = 0;
  std::uint64_t bad_signature = 0;
  std::uint64_t replayed = 0;
  /// Non-empty datagrams without a single frame (from the peer's address, once it is known).
  std::uint64_t no_frame = 0;
  std::uint64_t garbage_bytes = 0;    ///< Bytes dropped while looking for a frame start.
  std::uint64_t drain_limited = 0;    ///< Periods that left datagrams for the next one.
  std::uint64_t foreign_address = 0;  ///< Datagrams from another UDP address than the peer's.
  std::uint64_t foreign_system = 0;   ///< Valid frames from another sysid/compid.

  /// f(name, value) for each counter above, in order, under its name in the summaries.
  template <class F>
  void for_each(F&& f) const {
    f("datagrams", datagrams);
    f("frames", frames);
    f("empty", empty);
    f("oversize", oversize);
    f("malformed", malformed);
    f("unsigned", unsigned_frames);
    f("bad_signature", bad_signature);
    f("replayed", replayed);
    f("no_frame", no_frame);
    f("garbage_bytes", garbage_bytes);
    f("drain_limited", drain_limited);
    f("foreign_address", foreign_address);
    f("foreign_system", foreign_system);
  }
};

/// The first look at a datagram that was received (r.received): counts it, and counts it as
/// empty or oversize; true when it is worth parsing (neither). Reading goes on either way: an empty
/// datagram is not "nothing waiting".
[[nodiscard]] inline bool admit_datagram(const UdpReceive& r, LinkCounters& c) noexcept {
  ++c.datagrams;
  if (r.size == 0) {
    ++c.empty;
    return false;
  }
  if (r.truncated) {
    ++c.oversize;
    return false;
  }
  return true;
}

}  // namespace supertwist::mavlink
