#include "supertwist/mavlink/codec.hpp"

#include <cstring>

#include "supertwist/mavlink/crc.hpp"

namespace supertwist::mavlink {

std::size_t write_frame(const FrameHeader& h, std::uint32_t msgid, std::uint8_t crc_extra,
                        std::span<const std::uint8_t> payload, std::span<std::uint8_t> out,
                        const SignatureStamp* sign) noexcept {
  if (payload.size() > kMaxPayloadLength) return 0;
  // Trailing zero bytes are not sent (MAVLink 2 truncation); the first byte always is.
  std::size_t len = payload.size();
  while (len > 1 && payload[len - 1] == 0) --len;
  const std::size_t total =
      kHeaderLength + len + kChecksumLength + (sign != nullptr ? kSignatureLength : 0);
  if (out.size() < total) return 0;

  out[0] = kMagicV2;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = sign != nullptr ? kIncompatFlagSigned : 0;  // incompat_flags (under the checksum)
  out[3] = 0;                                          // compat_flags
  out[4] = h.seq;
  out[5] = h.sysid;
  out[6] = h.compid;
  out[7] = static_cast<std::uint8_t>(msgid & 0xFFU);
  out[8] = static_cast<std::uint8_t>((msgid >> 8) & 0xFFU);
  out[9] = static_cast<std::uint8_t>((msgid >> 16) & 0xFFU);
  if (len > 0) std::memcpy(out.data() + kHeaderLength, payload.data(), len);
  std::uint16_t crc = crc_calculate(out.subspan(1, kHeaderLength - 1 + len));
  crc = crc_accumulate(crc_extra, crc);
  out[kHeaderLength + len] = static_cast<std::uint8_t>(crc & 0xFFU);
  out[kHeaderLength + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  if (sign != nullptr) {
    std::size_t i = kHeaderLength + len + kChecksumLength;
    out[i++] = sign->link_id;
    for (int b = 0; b < 6; ++b) out[i++] = static_cast<std::uint8_t>(sign->timestamp >> (8 * b));
    compute_signature(*sign->key, out.first(i), out.subspan(i).first<kSignatureBytes>());
  }
  return total;
}

const char* to_string(RejectReason r) noexcept {
  switch (r) {
    case RejectReason::kNone:
      return "none";
    case RejectReason::kBadCrc:
      return "bad checksum";
    case RejectReason::kUnknownMessage:
      return "unknown message id";
    case RejectReason::kUnsupportedFlags:
      return "unsupported incompat_flags (signing)";
    case RejectReason::kMavlinkV1:
      return "MAVLink v1 frame";
    case RejectReason::kUnsigned:
      return "unsigned frame (a signing key is set)";
    case RejectReason::kBadSignature:
      return "bad signature";
    case RejectReason::kReplayed:
      return "replayed or stale signed frame";
  }
  return "?";
}

void Parser::drop(std::size_t n) noexcept {
  std::memmove(buffer_.data(), buffer_.data() + n, length_ - n);
  length_ -= n;
}

void Parser::reject(RejectReason r, std::size_t n) noexcept {
  last_reject_ = r;
  switch (r) {
    case RejectReason::kBadCrc:
      ++stats_.bad_crc;
      break;
    case RejectReason::kUnknownMessage:
      ++stats_.unknown_message;
      break;
    case RejectReason::kUnsupportedFlags:
      ++stats_.unsupported_flags;
      break;
    case RejectReason::kMavlinkV1:
      ++stats_.v1_frames;
      break;
    case RejectReason::kUnsigned:
      ++stats_.unsigned_frames;
      break;
    case RejectReason::kBadSignature:
      ++stats_.bad_signature;
      break;
    case RejectReason::kReplayed:
      ++stats_.replayed;
      break;
    case RejectReason::kNone:
      break;
  }
  drop(n);
}

namespace {
bool is_magic(std::uint8_t b) noexcept { return b == kMagicV2 || b == kMagicV1; }

bool checksum_ok(const std::uint8_t* frame, std::size_t checked_length,
                 std::uint8_t crc_extra) noexcept {
  std::uint16_t crc = crc_calculate(std::span<const std::uint8_t>(frame + 1, checked_length - 1));
  crc = crc_accumulate(crc_extra, crc);
  const std::uint16_t sent =
      static_cast<std::uint16_t>(frame[checked_length] | (frame[checked_length + 1] << 8));
  return crc == sent;
}

// Constant time in the bytes compared: the time taken says nothing about how many matched.
bool same_signature(const std::uint8_t* a, const std::uint8_t* b) noexcept {
  std::uint8_t diff = 0;
  for (std::size_t i = 0; i < kSignatureBytes; ++i) diff |= static_cast<std::uint8_t>(a[i] ^ b[i]);
  return diff == 0;
}
}  // namespace

bool Parser::step() noexcept {
  for (;;) {
    if (length_ == 0) return false;
    if (!is_magic(buffer_[0])) {
      std::size_t i = 1;
      while (i < length_ && !is_magic(buffer_[i])) ++i;
      stats_.discarded_bytes += i;
      drop(i);
      continue;
    }
    const bool v2 = buffer_[0] == kMagicV2;
    const std::size_t header = v2 ? kHeaderLength : kHeaderLengthV1;
    if (length_ < header) return false;
    const std::size_t payload_length = buffer_[1];
    const bool is_signed = v2 && (buffer_[2] & kIncompatFlagSigned) != 0;
    const std::size_t checked = header + payload_length;  // bytes the checksum follows
    const std::size_t total = checked + kChecksumLength + (is_signed ? kSignatureLength : 0);
    if (length_ < total) return false;

    const std::uint32_t msgid =
        v2 ? static_cast<std::uint32_t>(buffer_[7] | (buffer_[8] << 8) | (buffer_[9] << 16))
           : buffer_[5];
    const MessageSpec* spec = find_message_spec(msgid);
    if (spec == nullptr) {
      // Cannot be checked. A real frame is followed by the next frame's magic; noise is not.
      if (length_ < total + 1) return false;
      if (is_magic(buffer_[total])) {
        reject(v2 ? RejectReason::kUnknownMessage : RejectReason::kMavlinkV1, total);
      } else {
        ++stats_.discarded_bytes;
        drop(1);
      }
      continue;
    }
    if (!checksum_ok(buffer_.data(), checked, spec->crc_extra)) {
      if (v2) {
        reject(RejectReason::kBadCrc, 1);
      } else {
        ++stats_.discarded_bytes;  // a 0xFE in noise, not necessarily a broken v1 frame
        drop(1);
      }
      continue;
    }
    if (!v2) {
      reject(RejectReason::kMavlinkV1, total);
      continue;
    }
    std::uint8_t link_id = 0;
    std::uint64_t timestamp = 0;
    if (signed_) {
      if ((buffer_[2] & ~kIncompatFlagSigned) != 0) {  // bits not defined yet
        reject(RejectReason::kUnsupportedFlags, total);
        continue;
      }
      if (!is_signed) {
        reject(RejectReason::kUnsigned, total);
        continue;
      }
      const std::size_t block = checked + kChecksumLength;  // link id, timestamp, signature
      std::array<std::uint8_t, kSignatureBytes> expected{};
      compute_signature(signing_.key, std::span<const std::uint8_t>(buffer_.data(), block + 7),
                        expected);
      if (!same_signature(expected.data(), buffer_.data() + block + 7)) {
        reject(RejectReason::kBadSignature, total);
        continue;
      }
      link_id = buffer_[block];
      for (int b = 0; b < 6; ++b) {
        timestamp |= static_cast<std::uint64_t>(buffer_[block + 1 + b]) << (8 * b);
      }
      if (!streams_.accept(buffer_[5], buffer_[6], link_id, timestamp, signing_.clock())) {
        reject(RejectReason::kReplayed, total);
        continue;
      }
    } else if (buffer_[2] != 0) {
      // Signed frames need a key to be trusted; other bits are not defined yet.
      reject(RejectReason::kUnsupportedFlags, total);
      continue;
    }
    frame_.payload_length = static_cast<std::uint8_t>(payload_length);
    frame_.incompat_flags = buffer_[2];
    frame_.compat_flags = buffer_[3];
    frame_.seq = buffer_[4];
    frame_.sysid = buffer_[5];
    frame_.compid = buffer_[6];
    frame_.msgid = msgid;
    frame_.link_id = link_id;
    frame_.timestamp = timestamp;
    std::memcpy(frame_.payload.data(), buffer_.data() + kHeaderLength, payload_length);
    std::memset(frame_.payload.data() + payload_length, 0, kMaxPayloadLength - payload_length);
    ++stats_.frames;
    drop(total);
    return true;
  }
}

}  // namespace supertwist::mavlink
