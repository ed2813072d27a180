// Decodes fuzz bytes into the values the harnesses feed the library: doubles that are mostly
// plausible (so the fuzzer reaches deep code) and sometimes special (NaN, +-inf, -0, denormals,
// +-DBL_MAX, exact bit patterns), so every guard is exercised. Reads past the end give zeros.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace supertwist::fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  [[nodiscard]] bool empty() const noexcept { return pos_ >= size_; }
  [[nodiscard]] std::size_t remaining() const noexcept { return pos_ < size_ ? size_ - pos_ : 0; }

  std::uint8_t byte() noexcept { return pos_ < size_ ? data_[pos_++] : 0; }

  std::uint16_t u16() noexcept {
    const std::uint16_t lo = byte();
    return static_cast<std::uint16_t>(lo | (byte() << 8));
  }

  /// One double: the selector byte picks a special value, a raw bit pattern or a plausible value
  /// of magnitude up to `scale`.
  double real(double scale) noexcept {
    const std::uint8_t sel = byte();
    constexpr double kInf = std::numeric_limits<double>::infinity();
    switch (sel) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return kInf;
      case 2:
        return -kInf;
      case 3:
        return -0.0;
      case 4:
        return std::numeric_limits<double>::denorm_min();
      case 5:
        return std::numeric_limits<double>::max();
      case 6:
        return -std::numeric_limits<double>::max();
      case 7:
        return 1e300;
      case 8:
        return -1e300;
      case 9:
        return std::numeric_limits<double>::min();
      case 10: {
        std::uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(byte()) << (8 * i);
        double d = 0.0;
        std::memcpy(&d, &bits, sizeof d);
        return d;
      }
      default:
        break;
    }
    // Plausible: uniform in [-scale, scale], sometimes 1000x larger (a glitch in a sensor).
    const double u = static_cast<double>(u16()) / 65535.0 * 2.0 - 1.0;
    return sel >= 240 ? u * scale * 1000.0 : u * scale;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace supertwist::fuzz
