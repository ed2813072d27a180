#include "supertwist/mavlink/messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/crc.hpp"
#include "test_messages.hpp"

namespace supertwist::mavlink {
namespace {

using testing::distinct_message;
using testing::for_each_message_type;
using testing::same_bits;

template <class T>
constexpr std::string_view wire_type_name() {
  if constexpr (std::is_same_v<T, char>)
    return "char";
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return "uint8_t";
  else if constexpr (std::is_same_v<T, std::int8_t>)
    return "int8_t";
  else if constexpr (std::is_same_v<T, std::uint16_t>)
    return "uint16_t";
  else if constexpr (std::is_same_v<T, std::int16_t>)
    return "int16_t";
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return "uint32_t";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "int32_t";
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return "uint64_t";
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return "int64_t";
  else if constexpr (std::is_same_v<T, float>)
    return "float";
  else if constexpr (std::is_same_v<T, double>)
    return "double";
}

// Recomputes CRC_EXTRA as the MAVLink generator defines it: CRC-16/MCRF4XX over
// "MESSAGE_NAME ", then for every base field (wire order) "type " and "name ", plus the array
// length as one byte for arrays; the result is the low byte XOR the high byte. Extensions do not
// take part. It also measures the layout: base/total lengths and the size ordering.
class SpecAuditor {
 public:
  explicit SpecAuditor(const char* name) { text(name); }
  template <class T>
  void operator()(const char* name, const T&) {
    std::size_t elem = sizeof(T), count = 1;
    std::string_view type;
    if constexpr (requires { std::tuple_size<T>::value; }) {
      using E = typename T::value_type;
      elem = sizeof(E);
      count = std::tuple_size<T>::value;
      type = wire_type_name<E>();
    } else {
      type = wire_type_name<T>();
    }
    length += elem * count;
    if (in_extensions_) return;
    base_length += elem * count;
    if (elem > last_size_) sorted = false;  // base fields: largest type first
    last_size_ = elem;
    text(type);
    text(name);
    if (count > 1) crc_ = crc_accumulate(static_cast<std::uint8_t>(count), crc_);
  }
  void extensions() { in_extensions_ = true; }
  [[nodiscard]] std::uint8_t crc_extra() const {
    return static_cast<std::uint8_t>((crc_ & 0xFF) ^ (crc_ >> 8));
  }
  std::size_t base_length = 0, length = 0;
  bool sorted = true;

 private:
  void text(std::string_view s) {
    for (const char c : s) crc_ = crc_accumulate(static_cast<std::uint8_t>(c), crc_);
    crc_ = crc_accumulate(' ', crc_);
  }
  std::uint16_t crc_ = kCrcInit;
  std::size_t last_size_ = 8;
  bool in_extensions_ = false;
};

TEST(Messages, CrcExtraAndLengthsFollowFromTheFieldLists) {
  for_each_message_type([](auto m) {
    using M = decltype(m);
    SpecAuditor a(M::kSpec.name);
    M::visit_fields(m, a);
    EXPECT_EQ(a.crc_extra(), M::kSpec.crc_extra) << M::kSpec.name;
    EXPECT_EQ(a.base_length, M::kSpec.base_length) << M::kSpec.name;
    EXPECT_EQ(a.length, M::kSpec.length) << M::kSpec.name;
    EXPECT_TRUE(a.sorted) << M::kSpec.name << ": base fields not in wire order";
  });
}

TEST(Messages, SpecsMatchThePublishedNumbers) {
  // docs/design.md / common.xml: ids, CRC_EXTRA and the payload lengths quoted there.
  EXPECT_EQ(Heartbeat::kSpec.id, 0u);
  EXPECT_EQ(Heartbeat::kSpec.crc_extra, 50);
  EXPECT_EQ(SetAttitudeTarget::kSpec.id, 82u);
  EXPECT_EQ(SetAttitudeTarget::kSpec.crc_extra, 49);
  EXPECT_EQ(SetAttitudeTarget::kSpec.base_length, 39);
  EXPECT_EQ(SetAttitudeTarget::kSpec.length, 51);
  EXPECT_EQ(Odometry::kSpec.id, 331u);
  EXPECT_EQ(Odometry::kSpec.crc_extra, 91);
  EXPECT_EQ(Odometry::kSpec.base_length, 230);
  EXPECT_EQ(Odometry::kSpec.length, 233);
  EXPECT_EQ(LocalPositionNed::kSpec.crc_extra, 185);
  EXPECT_EQ(AttitudeQuaternion::kSpec.crc_extra, 246);
  EXPECT_EQ(AttitudeQuaternion::kSpec.length, 48);  // repr_offset_q extension
  EXPECT_EQ(CommandLong::kSpec.crc_extra, 152);
  EXPECT_EQ(CommandAck::kSpec.crc_extra, 143);
  EXPECT_EQ(CommandAck::kSpec.length, 10);
  EXPECT_EQ(Timesync::kSpec.crc_extra, 34);
  EXPECT_EQ(Timesync::kSpec.length, 18);  // target_system/component extensions
  EXPECT_EQ(Statustext::kSpec.crc_extra, 83);
  EXPECT_EQ(Statustext::kSpec.length, 54);
}

TEST(Messages, RegistryFindsEveryKnownIdAndNothingElse) {
  for_each_message_type([](auto m) {
    using M = decltype(m);
    const MessageSpec* s = find_message_spec(M::kSpec.id);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->crc_extra, M::kSpec.crc_extra);
  });
  EXPECT_EQ(find_message_spec(1), nullptr);
  EXPECT_EQ(find_message_spec(0xFFFFFF), nullptr);
}

TEST(Messages, EveryMessageRoundTripsThroughAFrame) {
  for_each_message_type([](auto m) {
    using M = decltype(m);
    const M in = distinct_message<M>(static_cast<int>(M::kSpec.id));
    std::array<std::uint8_t, kMaxFrameLength> buf{};
    const std::size_t n = encode_frame(in, {9, 1, 1}, buf);
    ASSERT_EQ(n, kHeaderLength + M::kSpec.length + kChecksumLength) << M::kSpec.name;
    Parser p;
    int got = 0;
    p.feed(std::span<const std::uint8_t>(buf.data(), n), [&](const Frame& f) {
      M out;
      ASSERT_TRUE(decode(f, out));
      EXPECT_TRUE(same_bits(in, out)) << M::kSpec.name;
      ++got;
    });
    EXPECT_EQ(got, 1) << M::kSpec.name;
  });
}

TEST(Messages, FieldsLandAtTheirWireOffsets) {
  SetAttitudeTarget m;
  m.time_boot_ms = 0x04030201;
  m.q = {1.0f, 0.0f, 0.0f, 0.0f};
  m.thrust = 0.5f;
  m.target_system = 7;
  m.target_component = 8;
  m.type_mask = 128;
  m.thrust_body = {0.0f, 0.0f, -1.0f};
  std::array<std::uint8_t, 51> p{};
  encode_payload(m, std::span<std::uint8_t, 51>(p));
  EXPECT_EQ(p[0], 0x01);
  EXPECT_EQ(p[3], 0x04);
  EXPECT_EQ(p[7], 0x3f);   // 1.0f = 0x3f800000, little-endian
  EXPECT_EQ(p[35], 0x3f);  // thrust 0.5f = 0x3f000000 at offset 32
  EXPECT_EQ(p[36], 7);
  EXPECT_EQ(p[37], 8);
  EXPECT_EQ(p[38], 128);
  EXPECT_EQ(p[50], 0xbf);  // -1.0f = 0xbf800000 at offset 47
}

TEST(Messages, WrongIdDoesNotDecode) {
  Frame f;
  f.msgid = Heartbeat::kSpec.id;
  Odometry o;
  o.x = 42.0f;
  EXPECT_FALSE(decode(f, o));
  EXPECT_EQ(o.x, 42.0f);
}

TEST(Messages, StatustextKeepsFiftyCharactersWithoutTerminator) {
  Statustext s;
  const std::string fifty(50, 'x');
  s.set_text(fifty + "overflow");
  EXPECT_EQ(s.text_view(), fifty);
  s.set_text("short");
  EXPECT_EQ(s.text_view(), "short");
  EXPECT_EQ(s.text[5], '\0');
}

TEST(Messages, NonFiniteFloatsArePassedThroughBitExactly) {
  SetAttitudeTarget in;
  in.body_roll_rate = std::numeric_limits<float>::quiet_NaN();
  in.body_pitch_rate = std::numeric_limits<float>::infinity();
  in.body_yaw_rate = -std::numeric_limits<float>::infinity();
  in.thrust = -0.0f;
  in.q[1] = std::numeric_limits<float>::denorm_min();
  std::array<std::uint8_t, kMaxFrameLength> buf{};
  const std::size_t n = encode_frame(in, {}, buf);
  Parser p;
  SetAttitudeTarget out;
  p.feed(std::span<const std::uint8_t>(buf.data(), n), [&](const Frame& f) { decode(f, out); });
  EXPECT_TRUE(std::isnan(out.body_roll_rate));
  EXPECT_EQ(out.body_pitch_rate, std::numeric_limits<float>::infinity());
  EXPECT_EQ(out.body_yaw_rate, -std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::signbit(out.thrust));
  EXPECT_EQ(out.q[1], std::numeric_limits<float>::denorm_min());
  EXPECT_TRUE(same_bits(in, out));
}

}  // namespace
}  // namespace supertwist::mavlink
