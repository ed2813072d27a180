// The one random-number source of a simulation run. The engine is MT19937-64, whose sequence the
// C++ standard fixes (std::mt19937_64); the uniform and normal transforms are written here (not
// std::*_distribution, whose algorithms are implementation-defined), so one seed gives the same
// numbers with every standard library. The engine is our own (Mt19937_64 below): the same
// numbers as std::mt19937_64, bit for bit (tested), three times faster here, because its state
// update has no data-dependent branch (libstdc++'s is a coin flip per word for the predictor). (The
// normal transform calls std::log and std::sqrt: sqrt is exact by IEEE 754 and glibc's log is
// correctly rounded in practice; another libm could differ in the last bit.)
#pragma once

#include <cmath>
#include <cstdint>

#include "supertwist/math/types.hpp"

namespace supertwist::sim {

/// MT19937-64 (Matsumoto and Nishimura; [rand.predef] mt19937_64): w = 64, n = 312, m = 156,
/// r = 31, a = 0xB5026F5AA96619E9, tempering (u, d) = (29, 0x5555555555555555), (s, b) = (17,
/// 0x71D67FFFEDA60000), (t, c) = (37, 0xFFF7EEE000000000), l = 43, seeded with f =
/// 6364136223846793005. Only what Random needs: seed and draw.
class Mt19937_64 {
 public:
  explicit Mt19937_64(std::uint64_t seed = 5489u) noexcept { this->seed(seed); }

  void seed(std::uint64_t s) noexcept {
    x_[0] = s;
    for (int i = 1; i < kN; ++i)
      x_[i] = 6364136223846793005ULL * (x_[i - 1] ^ (x_[i - 1] >> 62)) + static_cast<unsigned>(i);
    next_ = kN;
  }

  std::uint64_t operator()() noexcept {
    if (next_ >= kN) twist();
    std::uint64_t z = x_[next_++];
    z ^= (z >> 29) & 0x5555555555555555ULL;
    z ^= (z << 17) & 0x71D67FFFEDA60000ULL;
    z ^= (z << 37) & 0xFFF7EEE000000000ULL;
    return z ^ (z >> 43);
  }

 private:
  static constexpr int kN = 312, kM = 156;
  // One word of the state update: the upper bit of a, the lower 31 of b, through the twist matrix
  // (a mask instead of a branch), xored into c.
  static std::uint64_t twisted(std::uint64_t a, std::uint64_t b, std::uint64_t c) noexcept {
    const std::uint64_t y = (a & 0xFFFFFFFF80000000ULL) | (b & 0x7FFFFFFFULL);
    return c ^ (y >> 1) ^ ((0 - (y & 1U)) & 0xB5026F5AA96619E9ULL);
  }
  void twist() noexcept {
    for (int i = 0; i < kN - kM; ++i) x_[i] = twisted(x_[i], x_[i + 1], x_[i + kM]);
    for (int i = kN - kM; i < kN - 1; ++i) x_[i] = twisted(x_[i], x_[i + 1], x_[i + kM - kN]);
    x_[kN - 1] = twisted(x_[kN - 1], x_[0], x_[kM - 1]);
    next_ = 0;
  }
  std::uint64_t x_[kN] = {};
  int next_ = kN;
};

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
  Mt19937_64 engine_;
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
