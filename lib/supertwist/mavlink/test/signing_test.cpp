#include "supertwist/mavlink/signing.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "alloc_counter.hpp"
#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/crc.hpp"

namespace supertwist::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

// The test's clock: a timestamp the test sets [10 us since 2015-01-01 UTC].
std::uint64_t g_now = 0x0123456789ABULL;
std::uint64_t test_clock() noexcept { return g_now; }

SigningConfig config(std::uint8_t first = 1, std::uint8_t link_id = 7) {
  SigningConfig c;
  for (std::size_t i = 0; i < c.key.size(); ++i) {
    c.key[i] = static_cast<std::uint8_t>(first + 7 * i);
  }
  c.link_id = link_id;
  c.clock = test_clock;
  return c;
}

Heartbeat heartbeat() {
  Heartbeat h;
  h.type = kMavTypeQuadrotor;
  h.autopilot = kMavAutopilotPx4;
  h.base_mode = 157;
  h.custom_mode = 6u << 16;
  h.system_status = kMavStateActive;
  return h;
}

Bytes bytes(std::span<const std::uint8_t> s) { return Bytes(s.begin(), s.end()); }

struct Receiver {
  Parser parser;
  std::vector<Frame> frames;
  explicit Receiver(const SigningConfig& c) { parser.enable_signing(c); }
  void feed(const Bytes& b) {
    parser.reset();
    parser.feed(b, [&](const Frame& f) { frames.push_back(f); });
  }
};

// Recomputes the checksum after a test changed a byte under it (a forger's first step).
void fix_checksum(Bytes& f) {
  const std::size_t n = kHeaderLength + f[1];
  std::uint16_t c = crc_calculate(std::span<const std::uint8_t>(f).subspan(1, n - 1));
  c = crc_accumulate(Heartbeat::kSpec.crc_extra, c);
  f[n] = static_cast<std::uint8_t>(c & 0xFF);
  f[n + 1] = static_cast<std::uint8_t>(c >> 8);
}

TEST(Signing, SignatureMatchesAnIndependentSha256) {
  // Key bytes 1 + 7i, HEARTBEAT seq 42 from (1, 1), link 7, timestamp 0x0123456789AB. The
  // signature was computed with Python's hashlib, independently of this code:
  //   hashlib.sha256(key + frame[:-6]).digest()[:6]
  // and the checksum (incompat_flags 0x01 under it) with a separate CRC-16/MCRF4XX in Python.
  const Bytes expected{0xfd, 0x09, 0x01, 0x00, 0x2a, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00,
                       0x06, 0x00, 0x02, 0x0c, 0x9d, 0x04, 0x03, 0x54, 0x32, 0x07, 0xab, 0x89,
                       0x67, 0x45, 0x23, 0x01, 0xe2, 0x7b, 0xc0, 0x31, 0xc4, 0xc7};
  g_now = 0x0123456789ABULL;
  Sender s(1, 1);
  s.enable_signing(config());
  s.set_next_seq(42);
  EXPECT_EQ(bytes(s.pack(heartbeat())), expected);
  // The clock has not moved: the next timestamp is one more (…AC), signature again from hashlib.
  const Bytes second = bytes(s.pack(heartbeat()));
  ASSERT_EQ(second.size(), 34u);
  EXPECT_EQ(second[22], 0xac);
  EXPECT_EQ(Bytes(second.end() - 6, second.end()), (Bytes{0xbb, 0x1d, 0x21, 0x93, 0xfa, 0xae}));
}

TEST(Signing, SignedFramesWithTheSameKeyAreAccepted) {
  g_now = 1'000'000'000;
  Sender s(1, 1);
  s.enable_signing(config());
  Receiver r(config());
  for (int i = 0; i < 5; ++i) r.feed(bytes(s.pack(heartbeat())));
  ASSERT_EQ(r.frames.size(), 5u);
  EXPECT_EQ(r.frames[0].link_id, 7);
  EXPECT_EQ(r.frames[0].timestamp, 1'000'000'000u);
  EXPECT_EQ(r.frames[4].timestamp, 1'000'000'004u);  // strictly increasing on a still clock
  Heartbeat h;
  ASSERT_TRUE(decode(r.frames[4], h));
  EXPECT_EQ(h.custom_mode, 6u << 16);
  EXPECT_EQ(r.parser.stats().rejected(), 0u);
}

TEST(Signing, TamperedWrongKeyReplayedAndUnsignedFramesAreRejectedAndCounted) {
  g_now = 2'000'000'000;
  Sender s(1, 1);
  s.enable_signing(config());
  Receiver r(config());
  const Bytes good = bytes(s.pack(heartbeat()));

  Bytes payload_changed = good;  // custom_mode changed, checksum made right again
  payload_changed[12] ^= 0x01;
  fix_checksum(payload_changed);
  Bytes timestamp_changed = good;  // a later timestamp to pass the replay rule
  timestamp_changed[23] ^= 0x10;
  Bytes signature_changed = good;
  signature_changed[33] ^= 0x80;
  Bytes link_changed = good;
  link_changed[21] = 8;
  for (const Bytes* b : {&payload_changed, &timestamp_changed, &signature_changed, &link_changed})
    r.feed(*b);
  EXPECT_EQ(r.parser.stats().bad_signature, 4u);

  Sender other(1, 1);  // the right sysid, another key
  other.enable_signing(config(2));
  r.feed(bytes(other.pack(heartbeat())));
  EXPECT_EQ(r.parser.stats().bad_signature, 5u);

  Sender plain(1, 1);
  r.feed(bytes(plain.pack(heartbeat())));
  EXPECT_EQ(r.parser.stats().unsigned_frames, 1u);

  EXPECT_TRUE(r.frames.empty());
  r.feed(good);
  EXPECT_EQ(r.frames.size(), 1u);
  r.feed(good);  // the same frame again
  const Bytes older = bytes(s.pack(heartbeat()));
  const Bytes newer = bytes(s.pack(heartbeat()));
  r.feed(newer);
  r.feed(older);  // signed right, but older than the stream's last
  EXPECT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(r.parser.stats().replayed, 2u);
  EXPECT_EQ(r.parser.stats().bad_signature, 5u);
  EXPECT_EQ(r.parser.stats().unsigned_frames, 1u);
  EXPECT_EQ(r.parser.stats().malformed(), 0u);
  EXPECT_EQ(r.parser.stats().signing_rejected(), 8u);
  EXPECT_EQ(r.parser.last_reject(), RejectReason::kReplayed);
}

TEST(Signing, StreamsAreKeptApartBySystemComponentAndLink) {
  g_now = 3'000'000'000;
  Sender a(1, 1);
  a.enable_signing(config(1, 0));
  Sender b(1, 1);  // same system, another link: its own stream, with older timestamps
  b.enable_signing(config(1, 1));
  Sender c(2, 1);
  c.enable_signing(config(1, 0));
  Receiver r(config());
  r.feed(bytes(a.pack(heartbeat())));
  r.feed(bytes(a.pack(heartbeat())));
  g_now -= 10;
  r.feed(bytes(b.pack(heartbeat())));
  r.feed(bytes(c.pack(heartbeat())));
  EXPECT_EQ(r.frames.size(), 4u);
  EXPECT_EQ(r.parser.stats().rejected(), 0u);
}

TEST(Signing, ANewStreamMoreThanAMinuteOldIsRejected) {
  SigningStreams s;
  const std::uint64_t now = 10'000'000'000;
  EXPECT_FALSE(s.accept(1, 1, 0, now - kNewStreamMaxAge - 1, now));
  EXPECT_TRUE(s.accept(1, 1, 0, now - kNewStreamMaxAge, now));
  // Once open, a stream only needs newer timestamps.
  EXPECT_TRUE(s.accept(1, 1, 0, now - kNewStreamMaxAge + 1, now));
  EXPECT_FALSE(s.accept(1, 1, 0, now - kNewStreamMaxAge + 1, now));
  // Our timestamp is also the newest one accepted: a stream ahead of the clock moves it on.
  EXPECT_TRUE(s.accept(2, 1, 0, now + 2 * kNewStreamMaxAge, now));
  EXPECT_FALSE(s.accept(3, 1, 0, now, now));
  EXPECT_EQ(s.size(), 2u);
}

TEST(Signing, NoMoreThanTheMaximumNumberOfStreams) {
  SigningStreams s;
  for (std::size_t i = 0; i < kMaxSigningStreams; ++i) {
    EXPECT_TRUE(s.accept(static_cast<std::uint8_t>(i), 1, 0, 100, 100));
  }
  EXPECT_FALSE(s.accept(200, 1, 0, 101, 100));
  EXPECT_TRUE(s.accept(0, 1, 0, 101, 100));
}

TEST(Signing, WithoutAKeySignedFramesAreStillRejected) {
  g_now = 4'000'000'000;
  Sender s(1, 1);
  s.enable_signing(config());
  Parser p;
  std::size_t n = p.feed(s.pack(heartbeat()), [](const Frame&) {});
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(p.stats().unsupported_flags, 1u);
}

TEST(Signing, SignsAndChecksWithoutAllocating) {
  g_now = 5'000'000'000;
  Sender s(1, 1);
  s.enable_signing(config());
  Parser p;
  p.enable_signing(config());
  std::uint64_t n = 0;
  const test::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    n += p.feed(s.pack(heartbeat()), [](const Frame&) {});
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(n, 1000u);
}

class SigningKeyFile : public ::testing::Test {
 protected:
  std::filesystem::path dir_ =
      std::filesystem::temp_directory_path() / ("supertwist_signing_" + std::to_string(::getpid()));
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
};

constexpr const char* kHex = "000102030405060708090a0b0c0d0e0f101112131415161718191A1B1C1D1E1F";

TEST_F(SigningKeyFile, ReadsAKeyFromTheArgumentOrAFile) {
  SigningKey k{};
  std::string error;
  ASSERT_TRUE(load_signing_key(kHex, k, error)) << error;
  EXPECT_EQ(k[0], 0x00);
  EXPECT_EQ(k[26], 0x1A);
  EXPECT_EQ(k[31], 0x1F);
  SigningKey f{};
  ASSERT_TRUE(load_signing_key(write("key", std::string("  ") + kHex + "\n"), f, error)) << error;
  EXPECT_EQ(f, k);
}

TEST_F(SigningKeyFile, BadKeysAreOneLineErrorsThatNeverShowTheKey) {
  SigningKey k{};
  std::string error;
  const std::string short_key(62, 'a');
  EXPECT_FALSE(load_signing_key(short_key, k, error));
  EXPECT_EQ(error.find(short_key.substr(0, 8)), std::string::npos) << error;
  EXPECT_NE(error.find("62 hexadecimal characters given instead of 64"), std::string::npos)
      << error;

  const std::string secret = std::string(kHex).substr(0, 62) + "zz";
  const std::string p = write("bad", secret + "\n");
  EXPECT_FALSE(load_signing_key(p, k, error));
  EXPECT_EQ(error.find(secret.substr(0, 8)), std::string::npos) << error;
  EXPECT_NE(error.find(p + ": must hold exactly 64 hexadecimal characters"), std::string::npos)
      << error;
  EXPECT_EQ(error.find('\n'), std::string::npos);

  EXPECT_FALSE(load_signing_key((dir_ / "missing").string(), k, error));
  EXPECT_NE(error.find("neither 64 hexadecimal characters nor a readable file"), std::string::npos);
  EXPECT_FALSE(load_signing_key(dir_.string(), k, error));
  EXPECT_NE(error.find("not a regular file"), std::string::npos);
  EXPECT_FALSE(load_signing_key(write("big", std::string(2000, 'a')), k, error));
  EXPECT_NE(error.find("larger than 1 KiB"), std::string::npos);
}

}  // namespace
}  // namespace supertwist::mavlink
