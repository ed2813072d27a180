// Pure scalar helpers used by the super-twisting algorithms.
#pragma once

#include <cmath>

#include "supertwist/math/types.hpp"

namespace supertwist::math {

/// sign(x) with sign(0) = 0, as in the Filippov reading of (5) and (8b).
constexpr Scalar sign(Scalar x) noexcept { return Scalar((x > 0) - (x < 0)); }

/// sig(x) = |x|^(1/2) sign(x): the super-twisting proportional term of (5a), (8a), (11a).
inline Scalar sig(Scalar x) noexcept { return std::sqrt(std::abs(x)) * sign(x); }

/// Clamps x into [lo, hi]; requires lo <= hi.
constexpr Scalar clamp(Scalar x, Scalar lo, Scalar hi) noexcept {
  return x < lo ? lo : (x > hi ? hi : x);
}

/// Wraps an angle [rad] into [-pi, pi).
inline Scalar wrap_pi(Scalar angle) noexcept {
  Scalar a = std::fmod(angle + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

/// True when every coefficient of an Eigen expression is finite.
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  return m.allFinite();
}

inline bool all_finite(Scalar x) noexcept { return std::isfinite(x); }

}  // namespace supertwist::math
