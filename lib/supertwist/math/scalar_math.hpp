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
  // Angles in a control step are almost always within one turn: two compares instead of fmod,
  // which costs as much as the rest of the wrap-using step (14).
  if (angle >= -kPi && angle < kPi) return angle;
  if (angle >= kPi && angle < 3.0 * kPi) return angle - 2.0 * kPi;
  if (angle < -kPi && angle >= -3.0 * kPi) return angle + 2.0 * kPi;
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

namespace detail {
inline Scalar zero_if_finite(Scalar x) noexcept { return x * 0.0; }  // NaN for NaN and +-inf
template <typename Derived>
Scalar zero_if_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  return (m.array() * 0.0).sum();
}
}  // namespace detail

/// True when every scalar and every coefficient of every vector given is finite. One pass, no
/// branches per element: x * 0 is 0 for a finite x and NaN for NaN or +-inf (and never overflows),
/// so the sum of the products is finite exactly when all inputs are. For the checks at the top of
/// a control step, where Eigen's allFinite() per vector costs more than the maths it guards.
template <typename... Ts>
bool all_finite_values(const Ts&... xs) noexcept {
  return std::isfinite((detail::zero_if_finite(xs) + ... + 0.0));
}

}  // namespace supertwist::math
