// MAVLink 2 message signing: the 13 bytes after a signed frame's checksum, the key, the
// timestamps and the receiver's replay rule.
//
// A signed frame sets incompat_flags bit 0x01 (covered by the checksum) and ends with
//   link id (1 byte) | timestamp (6 bytes, little-endian) | signature (6 bytes)
// timestamp: units of 10 us since 2015-01-01 00:00:00 UTC; each sender's timestamps strictly
//   increase (per link id), also when it sends faster than one frame per 10 us.
// signature: the first 6 bytes of SHA-256(key[32] | header[10] | payload | crc[2] | link id |
//   timestamp[6]), header = the frame from the magic 0xFD through the message id.
//
// The receiver's rule (the MAVLink signing guide's, as PX4's mavlink library applies it): a frame
// is accepted when its signature is right and its timestamp is newer than the last one accepted
// from the same stream, a stream being one (sysid, compid, link id). The first frame of a stream
// not seen before is accepted only if its timestamp is at most one minute behind the receiver's
// own timestamp (its clock, or the newest timestamp it accepted if that is later), so a recording
// older than a minute cannot open a stream. Nothing limits a timestamp ahead of the clock (the
// guide does not: only a holder of the key can make one). A receiver follows kMaxSigningStreams
// streams; a further new one is rejected, as in PX4's library.
//
// Nothing here allocates: the SHA-256 context (nettle's) lives on the stack.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace supertwist::mavlink {

inline constexpr std::size_t kSigningKeyLength = 32;
inline constexpr std::size_t kSignatureBytes = 6;  ///< Of the 13-byte block, the signature.
/// The signing epoch 2015-01-01 00:00:00 UTC as a Unix time [s].
inline constexpr std::uint64_t kSigningEpochUnixS = 1420070400;
/// How far behind the receiver's timestamp the first frame of a new stream may be [10 us].
inline constexpr std::uint64_t kNewStreamMaxAge = 60ULL * 100000ULL;
inline constexpr std::size_t kMaxSigningStreams = 16;

using SigningKey = std::array<std::uint8_t, kSigningKeyLength>;

/// A signing time source [10 us since the signing epoch].
using SigningClock = std::uint64_t (*)() noexcept;

/// CLOCK_REALTIME as a signing timestamp [10 us since 2015-01-01 00:00:00 UTC].
[[nodiscard]] std::uint64_t signing_time_now() noexcept;

/// The 6-byte signature of `signed_part` (a frame from the magic through the timestamp, i.e.
/// everything but the last 6 bytes of a signed frame) under `key`.
void compute_signature(const SigningKey& key, std::span<const std::uint8_t> signed_part,
                       std::span<std::uint8_t, kSignatureBytes> out) noexcept;

/// What a signing end needs: the key, the link id it signs with, its time source.
struct SigningConfig {
  SigningKey key{};
  std::uint8_t link_id = 0;
  SigningClock clock = signing_time_now;
};

/// Reads a key given on the command line: either exactly 64 hexadecimal characters, or the path
/// of a regular file holding them (surrounding whitespace allowed, nothing else, at most 1 KiB).
/// Returns false with a one-line `error` that never contains the key or the file's content.
bool load_signing_key(const std::string& arg, SigningKey& key, std::string& error);

/// Last accepted timestamps per stream, and the receiver's own timestamp (the replay rule above).
class SigningStreams {
 public:
  /// True (and the stream's timestamp recorded) if `timestamp` may be accepted from the stream
  /// (sysid, compid, link_id) at local timestamp `now`.
  bool accept(std::uint8_t sysid, std::uint8_t compid, std::uint8_t link_id,
              std::uint64_t timestamp, std::uint64_t now) noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return n_; }
  void clear() noexcept { n_ = 0; }

 private:
  struct Stream {
    std::uint8_t sysid = 0;
    std::uint8_t compid = 0;
    std::uint8_t link_id = 0;
    std::uint64_t timestamp = 0;
  };
  std::array<Stream, kMaxSigningStreams> streams_{};
  std::size_t n_ = 0;
  std::uint64_t newest_ = 0;  ///< Newest timestamp accepted from any stream.
};

}  // namespace supertwist::mavlink
