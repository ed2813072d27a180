// CRC-16/MCRF4XX (the "X.25" checksum of MAVLink): polynomial x^16 + x^12 + x^5 + 1 (0x1021)
// processed LSB first (reflected, 0x8408), initial value 0xFFFF, no final XOR.
// A MAVLink v2 frame's checksum runs over every byte after the magic (header and payload), then
// over the message's CRC_EXTRA byte, which ties the frame to the sender's field layout.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace supertwist::mavlink {

inline constexpr std::uint16_t kCrcInit = 0xFFFF;

/// Folds one byte into a running CRC-16/MCRF4XX.
[[nodiscard]] constexpr std::uint16_t crc_accumulate(std::uint8_t byte,
                                                     std::uint16_t crc) noexcept {
  crc = static_cast<std::uint16_t>(crc ^ byte);
  for (int bit = 0; bit < 8; ++bit) {
    crc = (crc & 1U) ? static_cast<std::uint16_t>((crc >> 1) ^ 0x8408U)
                     : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

/// CRC-16/MCRF4XX of `bytes`, continuing from `crc` (kCrcInit for a fresh checksum).
[[nodiscard]] constexpr std::uint16_t crc_calculate(std::span<const std::uint8_t> bytes,
                                                    std::uint16_t crc = kCrcInit) noexcept {
  for (const std::uint8_t b : bytes) crc = crc_accumulate(b, crc);
  return crc;
}

}  // namespace supertwist::mavlink
