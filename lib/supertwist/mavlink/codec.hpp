// MAVLink v2 framing: encoder (payload truncation, checksum, per-sender sequence numbers) and a
// streaming parser (feed bytes, get complete, checked frames).
//
// Wire format of a v2 frame (all multi-byte values little-endian):
//   0xFD | len | incompat_flags | compat_flags | seq | sysid | compid | msgid (3 bytes) |
//   payload (len bytes) | crc low | crc high | [13-byte signature if incompat_flags & 0x01]
// The checksum is CRC-16/MCRF4XX over every byte after the magic up to the end of the payload,
// then over the message's CRC_EXTRA. Senders drop trailing zero bytes of the payload (keeping at
// least one); receivers zero-fill up to the message's full length.
//
// Signing (signing.hpp) is optional on both ends: a Sender with a key signs every frame, a Parser
// with a key accepts only signed frames whose signature and timestamp check out.
//
// Nothing here allocates: the parser and the sender own fixed buffers of kMaxFrameLength bytes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "supertwist/mavlink/messages.hpp"
#include "supertwist/mavlink/signing.hpp"

namespace supertwist::mavlink {

inline constexpr std::uint8_t kMagicV2 = 0xFD;
inline constexpr std::uint8_t kMagicV1 = 0xFE;
inline constexpr std::size_t kHeaderLength = 10;  ///< v2 header including the magic.
inline constexpr std::size_t kHeaderLengthV1 = 6;
inline constexpr std::size_t kChecksumLength = 2;
inline constexpr std::size_t kSignatureLength = 13;
inline constexpr std::size_t kMaxPayloadLength = 255;
inline constexpr std::size_t kMaxFrameLength =
    kHeaderLength + kMaxPayloadLength + kChecksumLength + kSignatureLength;  // 280
inline constexpr std::uint8_t kIncompatFlagSigned = 0x01;

/// The addressing part of a frame header.
struct FrameHeader {
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
};

/// One received, checked v2 frame. payload is zero-filled beyond payload_length.
struct Frame {
  std::uint8_t payload_length = 0;  ///< As received (after the sender's truncation) [bytes].
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;
  std::array<std::uint8_t, kMaxPayloadLength> payload{};
  /// Signed frames (accepted only by a parser with a key): the signature block's fields.
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;  ///< [10 us since 2015-01-01 UTC]
};

/// How one frame is signed: key, link id, timestamp [10 us since 2015-01-01 UTC].
struct SignatureStamp {
  const SigningKey* key = nullptr;
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;
};

/// Writes a v2 frame for `msgid` with the untruncated `payload` into `out`, truncating trailing
/// zero bytes (at least one byte stays) and appending the checksum, and with `sign` the 13-byte
/// signature block. Returns the frame length [bytes], or 0 if `out` is too small or the payload
/// longer than 255 bytes.
std::size_t write_frame(const FrameHeader& h, std::uint32_t msgid, std::uint8_t crc_extra,
                        std::span<const std::uint8_t> payload, std::span<std::uint8_t> out,
                        const SignatureStamp* sign = nullptr) noexcept;

/// Encodes `msg` as a v2 frame into `out` (kMaxFrameLength bytes always suffice). Returns the
/// frame length [bytes], 0 if `out` is too small.
template <class M>
std::size_t encode_frame(const M& msg, const FrameHeader& h, std::span<std::uint8_t> out,
                         const SignatureStamp* sign = nullptr) noexcept {
  std::array<std::uint8_t, M::kSpec.length> payload{};
  encode_payload(msg, std::span<std::uint8_t, M::kSpec.length>(payload));
  return write_frame(h, M::kSpec.id, M::kSpec.crc_extra, payload, out, sign);
}

/// Decodes `frame` as message M. Returns false (and leaves `out` alone) if the id differs.
template <class M>
bool decode(const Frame& frame, M& out) noexcept {
  if (frame.msgid != M::kSpec.id) return false;
  decode_payload(
      std::span<const std::uint8_t, M::kSpec.length>(frame.payload.data(), M::kSpec.length), out);
  return true;
}

/// One MAVLink sender (system id, component id) with its own sequence counter, which wraps
/// 255 -> 0. pack() encodes into the sender's buffer; the view stays valid until the next pack().
/// With enable_signing() every frame is signed, with a timestamp from the config's clock, or the
/// previous one + 1 if the clock has not moved on (timestamps strictly increase).
class Sender {
 public:
  Sender(std::uint8_t sysid, std::uint8_t compid) noexcept : sysid_(sysid), compid_(compid) {}

  void enable_signing(const SigningConfig& config) noexcept {
    signing_ = config;
    signed_ = true;
  }
  [[nodiscard]] bool signing() const noexcept { return signed_; }
  /// Timestamp of the last signed frame [10 us since 2015-01-01 UTC] (0: none yet).
  [[nodiscard]] std::uint64_t last_timestamp() const noexcept { return timestamp_; }

  template <class M>
  std::span<const std::uint8_t> pack(const M& msg) noexcept {
    SignatureStamp stamp;
    if (signed_) {
      const std::uint64_t now = signing_.clock();
      timestamp_ = now > timestamp_ ? now : timestamp_ + 1;
      stamp = {&signing_.key, signing_.link_id, timestamp_};
    }
    const std::size_t n =
        encode_frame(msg, {seq_, sysid_, compid_}, buffer_, signed_ ? &stamp : nullptr);
    seq_ = static_cast<std::uint8_t>(seq_ + 1);
    return {buffer_.data(), n};
  }
  /// Sequence number the next frame will carry.
  [[nodiscard]] std::uint8_t next_seq() const noexcept { return seq_; }
  void set_next_seq(std::uint8_t seq) noexcept { seq_ = seq; }
  [[nodiscard]] std::uint8_t sysid() const noexcept { return sysid_; }
  [[nodiscard]] std::uint8_t compid() const noexcept { return compid_; }

 private:
  std::uint8_t sysid_;
  std::uint8_t compid_;
  std::uint8_t seq_ = 0;
  bool signed_ = false;
  SigningConfig signing_{};
  std::uint64_t timestamp_ = 0;
  std::array<std::uint8_t, kMaxFrameLength> buffer_{};
};

/// Why the parser dropped a candidate frame.
enum class RejectReason : std::uint8_t {
  kNone = 0,
  kBadCrc,          ///< Known message, checksum wrong: the magic byte is skipped, bytes rescanned.
  kUnknownMessage,  ///< Message id not in kKnownMessages: the whole frame is skipped.
  kUnsupportedFlags,  ///< incompat_flags not understood (signed without a key): skipped whole.
  kMavlinkV1,         ///< A v1 frame (0xFE): skipped whole.
  kUnsigned,          ///< With a key: a frame without a signature, skipped whole.
  kBadSignature,      ///< With a key: the signature does not match, skipped whole.
  kReplayed,  ///< With a key: timestamp not newer than the stream's last (or a stale new stream).
};

/// Human-readable name of a reject reason.
const char* to_string(RejectReason r) noexcept;

/// Counters of everything the parser met, by outcome.
struct ParserStats {
  std::uint64_t frames = 0;  ///< Valid v2 frames of known messages delivered.
  std::uint64_t bad_crc = 0;
  std::uint64_t unknown_message = 0;
  std::uint64_t unsupported_flags = 0;  ///< Signed (without a key) or unknown-flagged frames.
  std::uint64_t v1_frames = 0;
  std::uint64_t discarded_bytes = 0;  ///< Bytes dropped while hunting for a frame start.
  // With a signing key (the parser's enable_signing()); see RejectReason.
  std::uint64_t unsigned_frames = 0;
  std::uint64_t bad_signature = 0;
  std::uint64_t replayed = 0;
  /// Frames that are not well-formed MAVLink v2 we can read.
  [[nodiscard]] std::uint64_t malformed() const noexcept {
    return bad_crc + unknown_message + unsupported_flags + v1_frames;
  }
  /// Well-formed frames that failed the signing checks.
  [[nodiscard]] std::uint64_t signing_rejected() const noexcept {
    return unsigned_frames + bad_signature + replayed;
  }
  [[nodiscard]] std::uint64_t rejected() const noexcept { return malformed() + signing_rejected(); }
};

/// Streaming MAVLink v2 parser. Feed it bytes in any chunking (a UDP datagram, one byte at a
/// time); it calls back once per complete, checked frame.
///
/// Resynchronisation: bytes before a magic are discarded. A candidate of a known message whose
/// checksum fails loses only its magic byte; the bytes after it are scanned again, so a real
/// frame hidden behind a corrupted one (or behind a false 0xFD) is still found. A frame whose id
/// is unknown cannot be checked; it is skipped whole when the byte after it is a magic (as in a
/// real stream), otherwise treated as noise and only its magic byte is dropped. The same holds
/// for MAVLink v1 frames (0xFE), which are checked where possible and then skipped.
class Parser {
 public:
  /// Feeds `bytes`; calls on_frame(const Frame&) for every complete frame. Returns their number.
  template <class OnFrame>
  std::size_t feed(std::span<const std::uint8_t> bytes, OnFrame&& on_frame) {
    std::size_t n = 0;
    for (const std::uint8_t b : bytes) {
      buffer_[length_++] = b;
      while (step()) {
        on_frame(static_cast<const Frame&>(frame_));
        ++n;
      }
    }
    return n;
  }
  /// From now on only signed frames are delivered, checked with `config.key`, their timestamps
  /// against the replay rule (signing.hpp) at config.clock's time; config.link_id is unused.
  void enable_signing(const SigningConfig& config) noexcept {
    signing_ = config;
    signed_ = true;
    streams_.clear();
  }
  [[nodiscard]] bool signing() const noexcept { return signed_; }
  /// Drops buffered bytes (e.g. after a link reset); the statistics and signing streams stay.
  void reset() noexcept { length_ = 0; }
  [[nodiscard]] const ParserStats& stats() const noexcept { return stats_; }
  void reset_stats() noexcept { stats_ = {}; }
  [[nodiscard]] RejectReason last_reject() const noexcept { return last_reject_; }
  /// Bytes held while waiting for the rest of a frame.
  [[nodiscard]] std::size_t buffered() const noexcept { return length_; }

 private:
  // Tries to complete one frame from the buffer; true if frame_ holds a new one.
  bool step() noexcept;
  void drop(std::size_t n) noexcept;
  void reject(RejectReason r, std::size_t n) noexcept;

  // One frame plus one byte of look-ahead (see the class comment).
  std::array<std::uint8_t, kMaxFrameLength + 1> buffer_{};
  std::size_t length_ = 0;
  Frame frame_{};
  ParserStats stats_{};
  bool signed_ = false;
  SigningConfig signing_{};
  SigningStreams streams_{};
  RejectReason last_reject_ = RejectReason::kNone;
};

}  // namespace supertwist::mavlink
