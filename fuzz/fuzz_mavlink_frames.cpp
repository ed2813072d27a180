// Fuzz target: valid MAVLink v2 frames with fuzzed payloads (structure-aware harness).
//
// Input: a sequence of records; each record is a control byte and then the payload bytes of one
// message (the message's full length; missing bytes are zero). The control byte picks the
// message (low nibble, modulo the known messages), and whether noise bytes come before the
// frame (bit 4), whether one byte of the frame is corrupted (bit 5), and the sequence number /
// ids come from the record too. Frames are built with the library's encoder (checksums right).
//
// Properties:
//   - clean stream (no noise, no corruption): every frame comes back exactly once, in order,
//     with its header and its payload as sent (zero-filled after the sender's truncation), in
//     one feed and byte by byte;
//   - any stream: no memory error or UB; every delivered frame passes its checksum, i.e. equals
//     a frame we built (corruption of one byte is always detected by CRC-16 when the frame is
//     still recognised) — checked by re-encoding the delivered payload and comparing it against
//     the frame bytes that were sent.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/crc.hpp"
#include "supertwist/mavlink/messages.hpp"

namespace {

using namespace supertwist::mavlink;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_mavlink_frames: property violated: %s\n", what);
  std::abort();
}

struct Sent {
  FrameHeader header;
  std::uint32_t msgid;
  std::array<std::uint8_t, kMaxPayloadLength> payload{};  // zero-filled, full message length
  std::vector<std::uint8_t> bytes;                        // the frame as sent (before corruption)
};

bool matches(const Frame& f, const Sent& s) {
  return f.msgid == s.msgid && f.seq == s.header.seq && f.sysid == s.header.sysid &&
         f.compid == s.header.compid && f.payload == s.payload;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<Sent> sent;
  std::vector<std::uint8_t> stream;
  bool clean = true;
  std::size_t pos = 0;
  auto next = [&]() -> std::uint8_t { return pos < size ? data[pos++] : 0; };
  while (pos < size && sent.size() < 64) {
    const std::uint8_t ctl = next();
    const MessageSpec& spec = kKnownMessages[(ctl & 0x0FU) % kKnownMessages.size()];
    Sent s;
    s.msgid = spec.id;
    s.header = {next(), next(), next()};
    for (std::size_t i = 0; i < spec.length; ++i) s.payload[i] = next();
    std::array<std::uint8_t, kMaxFrameLength> buf{};
    const std::size_t n =
        write_frame(s.header, spec.id, spec.crc_extra,
                    std::span<const std::uint8_t>(s.payload.data(), spec.length), buf);
    if (n == 0) fail("write_frame refused a known message");
    s.bytes.assign(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    if ((ctl & 0x10U) != 0) {  // noise before the frame: up to 8 bytes taken from the input
      clean = false;
      const std::size_t k = next() % 9U;
      for (std::size_t i = 0; i < k; ++i) stream.push_back(next());
    }
    std::vector<std::uint8_t> frame = s.bytes;
    if ((ctl & 0x20U) != 0) {  // corrupt one byte
      clean = false;
      const std::size_t at = next() % frame.size();
      frame[at] = static_cast<std::uint8_t>(frame[at] ^ (next() | 1U));
    }
    stream.insert(stream.end(), frame.begin(), frame.end());
    sent.push_back(std::move(s));
  }

  std::vector<Frame> got;
  Parser p;
  p.feed(stream, [&](const Frame& f) { got.push_back(f); });

  // Every delivered frame must be one we sent, byte for byte (re-encode and compare).
  for (const Frame& f : got) {
    const MessageSpec* spec = find_message_spec(f.msgid);
    if (spec == nullptr) fail("unknown message delivered");
    std::array<std::uint8_t, kMaxFrameLength> buf{};
    const std::size_t n =
        write_frame({f.seq, f.sysid, f.compid}, f.msgid, spec->crc_extra,
                    std::span<const std::uint8_t>(f.payload.data(), spec->length), buf);
    bool found = false;
    for (const Sent& s : sent) {
      if (s.bytes.size() == n && std::memcmp(s.bytes.data(), buf.data(), n) == 0) {
        found = true;
        break;
      }
    }
    // Noise (or a corrupted length byte) can, rarely, hold a well-formed frame with a right
    // checksum: a valid frame, not a parser error. Then its exact bytes (length as received,
    // checksum recomputed here) must occur in the stream.
    if (!found) {
      std::vector<std::uint8_t> raw = {kMagicV2,
                                       f.payload_length,
                                       f.incompat_flags,
                                       f.compat_flags,
                                       f.seq,
                                       f.sysid,
                                       f.compid,
                                       static_cast<std::uint8_t>(f.msgid & 0xFFU),
                                       static_cast<std::uint8_t>((f.msgid >> 8) & 0xFFU),
                                       static_cast<std::uint8_t>((f.msgid >> 16) & 0xFFU)};
      raw.insert(raw.end(), f.payload.begin(), f.payload.begin() + f.payload_length);
      std::uint16_t crc =
          crc_calculate(std::span<const std::uint8_t>(raw.data() + 1, raw.size() - 1));
      crc = crc_accumulate(spec->crc_extra, crc);
      raw.push_back(static_cast<std::uint8_t>(crc & 0xFFU));
      raw.push_back(static_cast<std::uint8_t>(crc >> 8));
      if (std::search(stream.begin(), stream.end(), raw.begin(), raw.end()) == stream.end()) {
        fail("delivered a frame that is not in the stream");
      }
    }
  }

  if (clean) {
    if (got.size() != sent.size()) fail("clean stream: frames lost or invented");
    for (std::size_t i = 0; i < sent.size(); ++i) {
      if (!matches(got[i], sent[i])) fail("clean stream: frame differs from the one sent");
    }
    // Byte by byte gives the same.
    Parser q;
    std::size_t i = 0;
    for (const std::uint8_t b : stream) {
      q.feed(std::span<const std::uint8_t>(&b, 1), [&](const Frame& f) {
        if (i >= sent.size() || !matches(f, sent[i]))
          fail("clean stream byte by byte: frame differs");
        ++i;
      });
    }
    if (i != sent.size()) fail("clean stream byte by byte: frames lost");
  }
  return 0;
}
