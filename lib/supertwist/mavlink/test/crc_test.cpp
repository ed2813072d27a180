#include "supertwist/mavlink/crc.hpp"

#include <gtest/gtest.h>

#include <array>
#include <string_view>

namespace supertwist::mavlink {
namespace {

std::span<const std::uint8_t> bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Crc, CheckValueOfCrc16Mcrf4xx) {
  // The catalogue check value of CRC-16/MCRF4XX (poly 0x1021 reflected, init 0xFFFF, no xorout).
  EXPECT_EQ(crc_calculate(bytes("123456789")), 0x6F91);
}

TEST(Crc, EmptyInputLeavesTheInitialValue) { EXPECT_EQ(crc_calculate(bytes("")), kCrcInit); }

TEST(Crc, AccumulatingInPiecesEqualsOneCall) {
  const std::uint16_t part = crc_calculate(bytes("12345"));
  EXPECT_EQ(crc_calculate(bytes("6789"), part), 0x6F91);
  std::uint16_t c = kCrcInit;
  for (const char ch : std::string_view("123456789"))
    c = crc_accumulate(static_cast<std::uint8_t>(ch), c);
  EXPECT_EQ(c, 0x6F91);
}

TEST(Crc, IsUsableAtCompileTime) {
  constexpr std::array<std::uint8_t, 9> kDigits{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  static_assert(crc_calculate(kDigits) == 0x6F91);
  SUCCEED();
}

TEST(Crc, MatchesTheChecksumOfARecordedHeartbeatFrame) {
  // HEARTBEAT from node-mavlink 2.3.0: CRC over bytes 1..18, then CRC_EXTRA 50.
  const std::array<std::uint8_t, 21> frame{0xfd, 0x09, 0x00, 0x00, 0x07, 0x01, 0x01,
                                           0x00, 0x00, 0x00, 0x00, 0x00, 0x06, 0x00,
                                           0x02, 0x0c, 0x9d, 0x04, 0x03, 0x04, 0x77};
  std::uint16_t c = crc_calculate(std::span<const std::uint8_t>(frame).subspan(1, 18));
  c = crc_accumulate(50, c);
  EXPECT_EQ(c & 0xFF, frame[19]);
  EXPECT_EQ(c >> 8, frame[20]);
}

}  // namespace
}  // namespace supertwist::mavlink
