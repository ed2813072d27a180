#include "supertwist/mavlink/codec.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "supertwist/mavlink/crc.hpp"
#include "test_messages.hpp"

namespace supertwist::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

template <class M>
Bytes frame_of(const M& m, FrameHeader h = {0, 1, 1}) {
  std::array<std::uint8_t, kMaxFrameLength> buf{};
  const std::size_t n = encode_frame(m, h, buf);
  return Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
}

Bytes raw_frame(std::uint32_t msgid, std::uint8_t crc_extra, const Bytes& payload,
                std::uint8_t incompat = 0, std::size_t signature = 0) {
  Bytes f{kMagicV2,
          static_cast<std::uint8_t>(payload.size()),
          incompat,
          0,
          3,
          1,
          1,
          static_cast<std::uint8_t>(msgid),
          static_cast<std::uint8_t>(msgid >> 8),
          static_cast<std::uint8_t>(msgid >> 16)};
  for (const std::uint8_t b : payload)
    f.push_back(b);  // (insert() trips a GCC 12 false -Warray-bounds)
  std::uint16_t c = crc_calculate(std::span<const std::uint8_t>(f).subspan(1));
  c = crc_accumulate(crc_extra, c);
  f.push_back(static_cast<std::uint8_t>(c & 0xFF));
  f.push_back(static_cast<std::uint8_t>(c >> 8));
  for (std::size_t i = 0; i < signature; ++i) f.push_back(static_cast<std::uint8_t>(0xA0 + i));
  return f;
}

Bytes v1_frame(std::uint8_t msgid, std::uint8_t crc_extra, const Bytes& payload) {
  Bytes f{kMagicV1, static_cast<std::uint8_t>(payload.size()), 5, 1, 1, msgid};
  for (const std::uint8_t b : payload)
    f.push_back(b);  // (insert() trips a GCC 12 false -Warray-bounds)
  std::uint16_t c = crc_calculate(std::span<const std::uint8_t>(f).subspan(1));
  c = crc_accumulate(crc_extra, c);
  f.push_back(static_cast<std::uint8_t>(c & 0xFF));
  f.push_back(static_cast<std::uint8_t>(c >> 8));
  return f;
}

struct Collected {
  std::vector<Frame> frames;
  Parser parser;
  void feed(const Bytes& b) {
    parser.feed(b, [&](const Frame& f) { frames.push_back(f); });
  }
};

Heartbeat heartbeat(std::uint32_t custom_mode) {
  Heartbeat h;
  h.type = kMavTypeQuadrotor;
  h.autopilot = kMavAutopilotPx4;
  h.base_mode = 157;
  h.custom_mode = custom_mode;
  h.system_status = kMavStateActive;
  return h;
}

// Recorded from node-mavlink 2.3.0 (an independent implementation), see tests/mavlink_interop.
const Bytes kNodeHeartbeat{0xfd, 0x09, 0x00, 0x00, 0x07, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00,
                           0x00, 0x06, 0x00, 0x02, 0x0c, 0x9d, 0x04, 0x03, 0x04, 0x77};
const Bytes kNodeSetAttitudeTarget{0xfd, 0x27, 0x00, 0x00, 0x2a, 0xff, 0xbe, 0x52, 0x00, 0x00, 0xd2,
                                   0x04, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x00,
                                   0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
                                   0x3f, 0x00, 0x00, 0x80, 0xbe, 0x00, 0x00, 0x00, 0x3e, 0x00, 0x00,
                                   0xc0, 0x3e, 0x01, 0x01, 0x80, 0x3c, 0xc4};

TEST(Codec, EncodesARecordedHeartbeatByteForByte) {
  EXPECT_EQ(frame_of(heartbeat(6u << 16), {7, 1, 1}), kNodeHeartbeat);
}

TEST(Codec, EncodesARecordedSetAttitudeTargetByteForByte) {
  SetAttitudeTarget m;
  m.time_boot_ms = 1234;
  m.body_roll_rate = 0.5f;
  m.body_pitch_rate = -0.25f;
  m.body_yaw_rate = 0.125f;
  m.thrust = 0.375f;
  m.target_system = 1;
  m.target_component = 1;
  m.type_mask = 128;
  // thrust_body is zero: the extension is truncated away and the frame is 39 bytes of payload.
  EXPECT_EQ(frame_of(m, {42, 255, 190}), kNodeSetAttitudeTarget);
}

TEST(Codec, DecodesARecordedFrameFieldByField) {
  Collected c;
  c.feed(kNodeSetAttitudeTarget);
  ASSERT_EQ(c.frames.size(), 1u);
  const Frame& f = c.frames[0];
  EXPECT_EQ(f.seq, 42);
  EXPECT_EQ(f.sysid, 255);
  EXPECT_EQ(f.compid, 190);
  EXPECT_EQ(f.payload_length, 39);
  SetAttitudeTarget m;
  ASSERT_TRUE(decode(f, m));
  EXPECT_EQ(m.time_boot_ms, 1234u);
  EXPECT_EQ(m.q[0], 1.0f);
  EXPECT_EQ(m.body_roll_rate, 0.5f);
  EXPECT_EQ(m.body_pitch_rate, -0.25f);
  EXPECT_EQ(m.body_yaw_rate, 0.125f);
  EXPECT_EQ(m.thrust, 0.375f);
  EXPECT_EQ(m.type_mask, 128);
  EXPECT_EQ(m.thrust_body[2], 0.0f);
}

TEST(Codec, TruncatesTrailingZerosButKeepsOneByte) {
  Heartbeat zero;
  zero.mavlink_version = 0;
  const Bytes f = frame_of(zero);
  EXPECT_EQ(f[1], 1);  // an all-zero payload still carries one byte
  EXPECT_EQ(f.size(), kHeaderLength + 1 + kChecksumLength);

  CommandAck ack;
  ack.command = kMavCmdDoSetMode;  // extensions zero: only the 3 base bytes, minus trailing zero
  EXPECT_EQ(frame_of(ack)[1], 1);  // 176 = 0xB0 0x00, result 0: truncated to 1 byte
  ack.result = kMavResultDenied;
  EXPECT_EQ(frame_of(ack)[1], 3);
}

TEST(Codec, ZeroFillsATruncatedPayload) {
  SetAttitudeTarget in;
  in.q = {0.5f, 0.5f, 0.5f, 0.5f};
  in.body_roll_rate = 1.0f;  // thrust, targets, type_mask, thrust_body all zero
  const Bytes f = frame_of(in);
  EXPECT_EQ(f[1], 24);  // ends with the last non-zero byte of body_roll_rate (offset 20..23)
  Collected c;
  SetAttitudeTarget dirty;
  dirty.thrust = 9.0f;  // a previous value must not survive the zero-fill
  c.feed(f);
  ASSERT_EQ(c.frames.size(), 1u);
  ASSERT_TRUE(decode(c.frames[0], dirty));
  EXPECT_EQ(dirty.body_roll_rate, 1.0f);
  EXPECT_EQ(dirty.thrust, 0.0f);
  EXPECT_EQ(dirty.type_mask, 0);
  for (std::size_t i = c.frames[0].payload_length; i < kMaxPayloadLength; ++i) {
    ASSERT_EQ(c.frames[0].payload[i], 0) << i;
  }
}

TEST(Codec, AcceptsAnEmptyPayloadAsAllZero) {
  // node-mavlink truncates an all-zero payload to nothing; MAVLink receivers must still cope.
  Collected c;
  c.feed(raw_frame(CommandAck::kSpec.id, CommandAck::kSpec.crc_extra, {}));
  ASSERT_EQ(c.frames.size(), 1u);
  CommandAck ack;
  ack.command = 5;
  ASSERT_TRUE(decode(c.frames[0], ack));
  EXPECT_EQ(ack.command, 0);
}

TEST(Codec, SequenceNumbersArePerSenderAndWrap) {
  Sender a(1, 1), b(2, 1);
  a.set_next_seq(250);
  Collected c;
  for (int i = 0; i < 10; ++i) {
    const auto fa = a.pack(heartbeat(0));
    c.feed(Bytes(fa.begin(), fa.end()));
    if (i % 2 == 0) {
      const auto fb = b.pack(heartbeat(0));
      c.feed(Bytes(fb.begin(), fb.end()));
    }
  }
  std::vector<int> seq_a, seq_b;
  for (const Frame& f : c.frames) (f.sysid == 1 ? seq_a : seq_b).push_back(f.seq);
  EXPECT_EQ(seq_a, (std::vector<int>{250, 251, 252, 253, 254, 255, 0, 1, 2, 3}));
  EXPECT_EQ(seq_b, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(a.next_seq(), 4);
}

TEST(Codec, ResynchronisesAfterRandomGarbageInAnyChunking) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255), gap(0, 40), chunk(1, 64);
  Sender s(1, 1);
  Bytes stream;
  const int n_frames = 300;
  for (int i = 0; i < n_frames; ++i) {
    for (int g = gap(rng); g > 0; --g) stream.push_back(static_cast<std::uint8_t>(byte(rng)));
    const auto f = (i % 3 == 0)   ? s.pack(heartbeat(static_cast<std::uint32_t>(i)))
                   : (i % 3 == 1) ? s.pack(testing::distinct_message<Odometry>(i))
                                  : s.pack(testing::distinct_message<SetAttitudeTarget>(i));
    stream.insert(stream.end(), f.begin(), f.end());
  }
  Parser p;
  std::vector<int> seqs;
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n =
        std::min<std::size_t>(static_cast<std::size_t>(chunk(rng)), stream.size() - at);
    p.feed(std::span<const std::uint8_t>(stream.data() + at, n),
           [&](const Frame& f) { seqs.push_back(f.seq); });
    at += n;
  }
  ASSERT_EQ(seqs.size(), static_cast<std::size_t>(n_frames));
  for (int i = 0; i < n_frames; ++i) EXPECT_EQ(seqs[static_cast<std::size_t>(i)], i % 256);
  EXPECT_GT(p.stats().discarded_bytes, 1000u);
  EXPECT_EQ(p.stats().frames, static_cast<std::uint64_t>(n_frames));
}

TEST(Codec, RejectsACorruptedFrameAndFindsTheNextOne) {
  Bytes bad = frame_of(heartbeat(1), {1, 1, 1});
  bad[12] ^= 0x40;  // one payload bit
  const Bytes good = frame_of(heartbeat(2), {2, 1, 1});
  Collected c;
  c.feed(bad);
  c.feed(good);
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].seq, 2);
  EXPECT_EQ(c.parser.stats().bad_crc, 1u);
  EXPECT_EQ(c.parser.last_reject(), RejectReason::kBadCrc);
}

TEST(Codec, ACorruptedLengthDoesNotSwallowTheFramesBehindIt) {
  Bytes bad = frame_of(heartbeat(1), {1, 1, 1});
  bad[1] = 200;  // claims a long payload: the parser waits, fails the CRC, then rescans
  Collected c;
  c.feed(bad);
  Sender s(1, 1);
  s.set_next_seq(10);
  for (int i = 0; i < 12; ++i) {
    const auto f = s.pack(heartbeat(static_cast<std::uint32_t>(i)));
    c.feed(Bytes(f.begin(), f.end()));
  }
  ASSERT_EQ(c.frames.size(), 12u);
  EXPECT_EQ(c.frames.front().seq, 10);
  EXPECT_EQ(c.parser.stats().bad_crc, 1u);
}

TEST(Codec, AFrameCutShortIsDroppedAndTheNextOneFound) {
  const Bytes full = frame_of(testing::distinct_message<Odometry>(1), {1, 1, 1});
  Bytes cut(full.begin(), full.begin() + 60);
  Collected c;
  c.feed(cut);
  EXPECT_EQ(c.frames.size(), 0u);
  EXPECT_EQ(c.parser.buffered(), 60u);
  // The cut frame claims 245 bytes: it fails only once that many have arrived.
  for (std::uint8_t seq = 2; seq < 14; ++seq) c.feed(frame_of(heartbeat(seq), {seq, 1, 1}));
  ASSERT_EQ(c.frames.size(), 12u);
  EXPECT_EQ(c.frames[0].seq, 2);
  EXPECT_EQ(c.parser.stats().bad_crc, 1u);
}

TEST(Codec, SkipsMavlinkV1FramesSafely) {
  Bytes hb_payload(9, 0);
  hb_payload[4] = 2;
  const Bytes v1_known = v1_frame(0, 50, hb_payload);
  const Bytes v1_unknown = v1_frame(200, 0, Bytes(20, 0xFD));  // payload full of v2 magics
  Collected c;
  c.feed(v1_known);
  c.feed(v1_unknown);
  c.feed(frame_of(heartbeat(7), {3, 1, 1}));
  c.feed(v1_known);
  c.feed(frame_of(heartbeat(8), {4, 1, 1}));
  ASSERT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.frames[0].seq, 3);
  EXPECT_EQ(c.frames[1].seq, 4);
  EXPECT_EQ(c.parser.stats().v1_frames, 3u);
  EXPECT_EQ(c.parser.stats().bad_crc, 0u);
}

TEST(Codec, SkipsUnknownMessagesWhole) {
  Bytes payload(40, kMagicV2);  // magics inside must not start candidates
  const Bytes unknown = raw_frame(9999, 0x11, payload);
  Collected c;
  c.feed(unknown);
  c.feed(frame_of(heartbeat(5), {6, 1, 1}));
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].seq, 6);
  EXPECT_EQ(c.parser.stats().unknown_message, 1u);
  EXPECT_EQ(c.parser.stats().bad_crc, 0u);
  EXPECT_EQ(c.parser.stats().discarded_bytes, 0u);
}

TEST(Codec, RejectsSignedFramesItCannotVerify) {
  Bytes hb(9, 0);
  hb[4] = 2;
  const Bytes signed_frame = raw_frame(0, 50, hb, kIncompatFlagSigned, kSignatureLength);
  const Bytes future_flag = raw_frame(0, 50, hb, 0x02);
  Collected c;
  c.feed(signed_frame);
  c.feed(future_flag);
  c.feed(frame_of(heartbeat(5), {6, 1, 1}));
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].seq, 6);
  EXPECT_EQ(c.parser.stats().unsupported_flags, 2u);
  EXPECT_EQ(c.parser.stats().bad_crc, 0u);
}

TEST(Codec, AcceptsALongerPayloadThanKnownAndIgnoresTheExtraBytes) {
  // A newer common.xml may append extensions; the known fields must still be read.
  Bytes payload(30, 0x55);
  payload[0] = 0x01;
  payload[1] = payload[2] = payload[3] = 0x00;  // custom_mode = 1
  Collected c;
  c.feed(raw_frame(0, 50, payload));
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].payload_length, 30);
  Heartbeat h;
  ASSERT_TRUE(decode(c.frames[0], h));
  EXPECT_EQ(h.custom_mode, 1u);
  EXPECT_EQ(h.mavlink_version, 0x55);
}

TEST(Codec, HandlesTheLargestPossibleFrame) {
  Collected c;
  c.feed(raw_frame(Odometry::kSpec.id, Odometry::kSpec.crc_extra, Bytes(255, 0x7F)));
  c.feed(raw_frame(123456, 0, Bytes(255, 0x7F), kIncompatFlagSigned, kSignatureLength));
  c.feed(frame_of(heartbeat(5), {6, 1, 1}));
  ASSERT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.frames[0].payload_length, 255);
  EXPECT_EQ(c.parser.stats().unknown_message, 1u);
}

TEST(Codec, WriteFrameRefusesATooSmallBuffer) {
  std::array<std::uint8_t, 20> small{};
  EXPECT_EQ(encode_frame(heartbeat(1), {}, small), 0u);
  std::array<std::uint8_t, 21> exact{};
  EXPECT_EQ(encode_frame(heartbeat(1u << 24), {}, exact), 21u);
}

TEST(Codec, PacksAndParsesWithoutAllocating) {
  Sender s(1, 1);
  Parser p;
  Odometry odo = testing::distinct_message<Odometry>(3);
  SetAttitudeTarget sp = testing::distinct_message<SetAttitudeTarget>(4);
  Heartbeat hb = heartbeat(6u << 16);
  Statustext st;
  st.set_text("no allocation");
  std::uint64_t decoded = 0;
  const test::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    auto on_frame = [&](const Frame& f) {
      Odometry o;
      SetAttitudeTarget t;
      Heartbeat h;
      Statustext x;
      decoded += decode(f, o) + decode(f, t) + decode(f, h) + decode(f, x);
    };
    p.feed(s.pack(odo), on_frame);
    p.feed(s.pack(sp), on_frame);
    p.feed(s.pack(hb), on_frame);
    p.feed(s.pack(st), on_frame);
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(decoded, 4000u);
}

}  // namespace
}  // namespace supertwist::mavlink
