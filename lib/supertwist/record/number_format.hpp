// Number formatting shared by every file supertwist writes (CSV, JSON, YAML): the shortest text
// that reads back to the same double, so outputs are exact and byte-reproducible.
#pragma once

#include <charconv>
#include <string>

#include "supertwist/math/types.hpp"

namespace supertwist::record {

/// Shortest round-trip decimal form of v ("0.8", "1e-05", "-0"); "nan", "inf", "-inf" otherwise.
inline std::string format_number(Scalar v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// Appends the shortest round-trip form of v to out (no allocation when out has capacity).
inline void append_number(std::string& out, Scalar v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace supertwist::record
