// Helpers shared by the MAVLink tests: fill a message with distinct non-zero values, compare two
// messages bit by bit (NaN-safe), and visit all message types.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <tuple>
#include <type_traits>

#include "supertwist/mavlink/messages.hpp"

namespace supertwist::mavlink::testing {

using AllMessages = std::tuple<Heartbeat, AttitudeQuaternion, LocalPositionNed, CommandLong,
                               CommandAck, SetAttitudeTarget, Timesync, Statustext, Odometry>;

template <class F>
void for_each_message_type(F&& f) {
  std::apply([&](auto... m) { (f(m), ...); }, AllMessages{});
}

/// Assigns every field a distinct, non-zero value derived from `seed` (floats non-integral).
class DistinctFiller {
 public:
  explicit DistinctFiller(int seed) : k_(seed) {}
  template <class T>
  void operator()(const char*, T& v) {
    if constexpr (requires { std::tuple_size<T>::value; }) {
      for (auto& e : v) set(e);
    } else {
      set(v);
    }
  }
  void extensions() {}

 private:
  template <class T>
  void set(T& v) {
    ++k_;
    if constexpr (std::is_floating_point_v<T>) {
      v = static_cast<T>(k_) * T(0.37) - T(3.5);
    } else if constexpr (std::is_same_v<T, char>) {
      v = static_cast<char>('A' + k_ % 26);
    } else {
      v = static_cast<T>(static_cast<T>(k_ * 7 + 1) | T(1));
    }
  }
  int k_;
};

template <class M>
M distinct_message(int seed = 0) {
  M m;
  DistinctFiller f(seed);
  M::visit_fields(m, f);
  return m;
}

/// Bitwise equality of all fields (a NaN equals the same NaN).
template <class M>
bool same_bits(const M& a, const M& b) {
  std::array<std::uint8_t, M::kSpec.length> pa{}, pb{};
  encode_payload(a, std::span<std::uint8_t, M::kSpec.length>(pa));
  encode_payload(b, std::span<std::uint8_t, M::kSpec.length>(pb));
  return pa == pb;
}

}  // namespace supertwist::mavlink::testing
