// A ULog file assembled message by message, for the tests of the ULog reader and of the flights
// read from it.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string>

namespace supertwist::test {

template <typename T>
std::string bytes_of(T v) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  return s;
}
inline std::string u8(std::uint8_t v) { return bytes_of(v); }
inline std::string u16(std::uint16_t v) { return bytes_of(v); }
inline std::string u64(std::uint64_t v) { return bytes_of(v); }

/// A ULog file assembled message by message (PX4's "ULog File Format").
struct LogBuilder {
  std::string bytes;
  explicit LogBuilder(std::uint8_t version = 1, std::uint64_t timestamp = 1234567) {
    bytes = std::string("ULog\x01\x12\x35", 7) + u8(version) + u64(timestamp);
  }
  LogBuilder& msg(char type, const std::string& payload) {
    bytes += u16(static_cast<std::uint16_t>(payload.size())) + std::string(1, type) + payload;
    return *this;
  }
  LogBuilder& flags(std::uint8_t compat0, std::uint8_t incompat0,
                    std::array<std::uint64_t, 3> offsets = {}, std::size_t incompat_byte = 0) {
    std::string compat(8, '\0');
    std::string incompat(8, '\0');
    compat[0] = static_cast<char>(compat0);
    incompat[incompat_byte] = static_cast<char>(incompat0);
    std::string p = compat + incompat;
    for (auto o : offsets) {
      p += u64(o);
    }
    return msg('B', p);
  }
  LogBuilder& format(const std::string& text) { return msg('F', text); }
  LogBuilder& key_value(char type, const std::string& prefix, const std::string& key,
                        const std::string& value) {
    return msg(type, prefix + u8(static_cast<std::uint8_t>(key.size())) + key + value);
  }
  LogBuilder& add(std::uint8_t multi_id, std::uint16_t msg_id, const std::string& name) {
    return msg('A', u8(multi_id) + u16(msg_id) + name);
  }
  LogBuilder& data(std::uint16_t msg_id, const std::string& payload) {
    return msg('D', u16(msg_id) + payload);
  }
  [[nodiscard]] std::size_t size() const { return bytes.size(); }
};

}  // namespace supertwist::test
