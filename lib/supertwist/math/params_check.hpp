// Argument checks shared by the params structs: each throws std::invalid_argument
// with the field's name, its value and the allowed range.
#pragma once

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

#include "supertwist/math/types.hpp"

namespace supertwist::check {

inline std::string format_value(Scalar v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

[[noreturn]] inline void fail(std::string_view field, Scalar value, std::string_view range) {
  throw std::invalid_argument(std::string(field) + " = " + format_value(value) +
                              " is out of range (" + std::string(range) + ")");
}

inline void finite(std::string_view field, Scalar v) {
  if (!std::isfinite(v)) fail(field, v, "must be finite");
}
inline void positive(std::string_view field, Scalar v) {
  if (!std::isfinite(v) || !(v > 0.0)) fail(field, v, "must be finite and > 0");
}
inline void non_negative(std::string_view field, Scalar v) {
  if (!std::isfinite(v) || v < 0.0) fail(field, v, "must be finite and >= 0");
}
inline void in_range(std::string_view field, Scalar v, Scalar lo, Scalar hi) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    fail(field, v, "must be in [" + format_value(lo) + ", " + format_value(hi) + "]");
  }
}

}  // namespace supertwist::check
