// The one random-number source of a simulation run. std::mt19937_64's sequence is fixed by the
// C++ standard; the uniform and normal transforms are written here (not std::*_distribution,
// whose algorithms are implementation-defined), so one seed gives the same numbers with every
// standard library. (The normal transform calls std::log and std::sqrt: sqrt is exact by IEEE 754
// and glibc's log is correctly rounded in practice; another libm could differ in the last bit.)
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "supertwist/math/types.hpp"

namespace supertwist::sim {

class Random {
 public:
  explicit Random(std::uint64_t seed = 1) noexcept : engine_(seed) {}

  void seed(std::uint64_t s) noexcept {
    engine_.seed(s);
    has_spare_ = false;
  }

  /// Uniform in [0, 1): the top 53 bits of one engine output times 2^-53.
  Scalar uniform() noexcept { return static_cast<Scalar>(engine_() >> 11) * 0x1.0p-53; }

  /// Standard normal by Marsaglia's polar form of Box-Muller; the second value of each pair is
  /// cached and returned by the next call.
  Scalar normal() noexcept;

  /// sigma * N(0, 1); draws nothing when sigma == 0 (noise switched off).
  Scalar normal(Scalar sigma) noexcept { return sigma == 0.0 ? 0.0 : sigma * normal(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  Scalar spare_ = 0.0;
};

inline Scalar Random::normal() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  Scalar u, v, s;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const Scalar m = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * m;
  has_spare_ = true;
  return u * m;
}

}  // namespace supertwist::sim
