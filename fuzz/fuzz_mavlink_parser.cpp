// Fuzz target: the MAVLink v2 streaming parser (mavlink::Parser::feed) on arbitrary bytes.
//
// Input: byte 0 seeds the chunking; the rest is the byte stream. The stream is fed twice, once
// in one piece and once in chunks of 1..16 bytes, to two parsers.
//
// Properties: no memory error or UB (ASan, UBSan); every delivered frame has a known id and a
// payload zero-filled beyond its length, and decodes as its message (payload re-encodes to the
// same bytes, since floats are carried bit-exactly); the parser never buffers more than one
// frame plus look-ahead; the chunking does not change which frames come out, nor the counters;
// every ODOMETRY that converts as kOk gives a finite state. The same two feeds go to two parsers
// with a signing key (fixed key and clock): the same properties, their signing counters also
// independent of the chunking, and nothing delivered that is not signed.
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/messages.hpp"
#include "supertwist/mavlink/vehicle_state.hpp"

namespace {

using namespace supertwist::mavlink;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_mavlink_parser: property violated: %s\n", what);
  std::abort();
}

template <class M>
void check_as(const Frame& f) {
  M msg{};
  if (!decode(f, msg)) return;
  std::array<std::uint8_t, M::kSpec.length> again{};
  encode_payload(msg, std::span<std::uint8_t, M::kSpec.length>(again));
  if (std::memcmp(again.data(), f.payload.data(), M::kSpec.length) != 0) {
    fail("payload does not re-encode to the same bytes");
  }
  if constexpr (std::is_same_v<M, Odometry>) {
    VehicleState s;
    if (state_from_odometry(msg, s) == StateStatus::kOk &&
        !(s.x_W.allFinite() && s.v_W.allFinite() && s.omega_B.allFinite() &&
          s.q_WB.coeffs().allFinite())) {
      fail("state_from_odometry returned kOk with a non-finite state");
    }
  }
  if constexpr (std::is_same_v<M, SetAttitudeTarget>) {
    const RatesThrust c = rates_thrust_from_setpoint(msg);
    (void)c;
  }
}

// What one frame contributes to the comparison between the two feeds.
struct Seen {
  std::uint32_t msgid;
  std::uint8_t len;
  std::uint8_t seq;
  std::uint16_t sum;
};

// `flags`: the incompat_flags a delivered frame must have (0 without a key, signed with one).
void check_frame(const Frame& f, std::vector<Seen>& seen, std::uint8_t flags = 0) {
  const MessageSpec* spec = find_message_spec(f.msgid);
  if (spec == nullptr) fail("frame with an unknown message id delivered");
  if (f.incompat_flags != flags) fail("frame with other incompat_flags delivered");
  for (std::size_t i = f.payload_length; i < f.payload.size(); ++i) {
    if (f.payload[i] != 0) fail("payload not zero-filled beyond its length");
  }
  check_as<Heartbeat>(f);
  check_as<AttitudeQuaternion>(f);
  check_as<LocalPositionNed>(f);
  check_as<CommandLong>(f);
  check_as<CommandAck>(f);
  check_as<SetAttitudeTarget>(f);
  check_as<Timesync>(f);
  check_as<Statustext>(f);
  check_as<Odometry>(f);
  std::uint16_t sum = 0;
  for (std::size_t i = 0; i < f.payload_length; ++i)
    sum = static_cast<std::uint16_t>(sum * 31U + f.payload[i]);
  seen.push_back({f.msgid, f.payload_length, f.seq, sum});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t chunk_seed = data[0];
  const std::span<const std::uint8_t> stream(data + 1, size - 1);

  std::vector<Seen> whole;
  std::vector<Seen> chunked;
  Parser a;
  const std::size_t n_whole = a.feed(stream, [&](const Frame& f) { check_frame(f, whole); });
  if (a.buffered() > kMaxFrameLength) fail("parser buffers more than one frame");

  Parser b;
  std::size_t n_chunked = 0;
  std::size_t pos = 0;
  unsigned state = chunk_seed;
  while (pos < stream.size()) {
    state = state * 1103515245U + 12345U;
    const std::size_t n = std::min<std::size_t>(1 + ((state >> 16) % 16U), stream.size() - pos);
    n_chunked += b.feed(stream.subspan(pos, n), [&](const Frame& f) { check_frame(f, chunked); });
    if (b.buffered() > kMaxFrameLength) fail("parser buffers more than one frame");
    pos += n;
  }

  if (n_whole != whole.size() || n_chunked != chunked.size())
    fail("feed() count differs from callbacks");
  if (whole.size() != chunked.size()) fail("chunking changed the number of frames");
  for (std::size_t i = 0; i < whole.size(); ++i) {
    if (std::memcmp(&whole[i], &chunked[i], sizeof(Seen)) != 0) fail("chunking changed a frame");
  }
  const ParserStats& sa = a.stats();
  const ParserStats& sb = b.stats();
  if (sa.frames != n_whole || sa.frames != sb.frames || sa.bad_crc != sb.bad_crc ||
      sa.unknown_message != sb.unknown_message || sa.unsupported_flags != sb.unsupported_flags ||
      sa.v1_frames != sb.v1_frames || sa.discarded_bytes != sb.discarded_bytes ||
      a.buffered() != b.buffered()) {
    fail("chunking changed the parser's counters");
  }

  // With a key.
  SigningConfig key;
  key.key.fill(0x5A);
  key.clock = []() noexcept -> std::uint64_t { return 1'000'000'000'000ULL; };
  Parser c;
  c.enable_signing(key);
  std::vector<Seen> signed_whole;
  const auto check_signed = [&](const Frame& f, std::vector<Seen>& out) {
    check_frame(f, out, kIncompatFlagSigned);  // an unsigned frame never gets past the key
  };
  c.feed(stream, [&](const Frame& f) { check_signed(f, signed_whole); });
  if (c.buffered() > kMaxFrameLength) fail("parser buffers more than one frame");
  Parser d;
  d.enable_signing(key);
  std::vector<Seen> signed_chunked;
  pos = 0;
  state = chunk_seed;
  while (pos < stream.size()) {
    state = state * 1103515245U + 12345U;
    const std::size_t n = std::min<std::size_t>(1 + ((state >> 16) % 16U), stream.size() - pos);
    d.feed(stream.subspan(pos, n), [&](const Frame& f) { check_signed(f, signed_chunked); });
    pos += n;
  }
  const ParserStats& sc = c.stats();
  const ParserStats& sd = d.stats();
  if (signed_whole.size() != signed_chunked.size() || sc.frames != sd.frames ||
      sc.unsigned_frames != sd.unsigned_frames || sc.bad_signature != sd.bad_signature ||
      sc.replayed != sd.replayed || sc.malformed() != sd.malformed() ||
      sc.discarded_bytes != sd.discarded_bytes) {
    fail("chunking changed the signing parser's frames or counters");
  }
  // A key changes what is done with the well-formed frames, not which ones are found: every frame
  // the keyless parser delivered or refused for its flags, the keyed one delivered or refused.
  if (sc.frames + sc.signing_rejected() + sc.unsupported_flags !=
          sa.frames + sa.unsupported_flags ||
      sc.bad_crc != sa.bad_crc || sc.discarded_bytes != sa.discarded_bytes)
    fail("a key changed which frames are found");
  return 0;
}
