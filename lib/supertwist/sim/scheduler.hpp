// Multi-rate scheduling on integer physics ticks, without drift. A task of rate r [Hz] on a base
// (physics) rate R [Hz] fires at tick n when floor(n r / R) increments, and always at n = 0:
// over N ticks it fires exactly 1 + floor((N - 1) r / R) times -- e.g. 7200 mocap samples (120 Hz)
// and 12000 controller steps (200 Hz) in 60 s at 1 kHz. Integer arithmetic only.
#pragma once

#include <cstdint>

#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::sim {

/// Rates of the simulation loop [Hz], integers so that the schedule is exact.
struct Rates {
  int physics_hz = 1000;     ///< RK4 step rate, > 0 (e.g. 2000 or 4000 for a smaller step).
  int inner_loop_hz = 1000;  ///< Gyro + rate controller + mixer, in (0, physics_hz].
  int controller_hz = 200;  ///< Observer + position controller (paper: 200 Hz), in (0, physics_hz].
  int mocap_hz = 120;       ///< Motion capture (paper: 120 Hz), in (0, physics_hz].

  [[nodiscard]] Scalar physics_dt() const noexcept { return 1.0 / physics_hz; }
  /// The table, plus: inner_loop and controller divide physics, mocap <= physics. Throws
  /// fields::FieldError (a std::invalid_argument) naming the key ("rates.controller").
  void validate() const;

  static constexpr const char* kSection = "rates";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    constexpr Range kHz = Range::closed(1, 1000000);
    v(Field{"physics", "Hz", kHz}, p.physics_hz);
    v(Field{"inner_loop", "Hz", kHz}, p.inner_loop_hz);
    v(Field{"controller", "Hz", kHz}, p.controller_hz);
    v(Field{"mocap", "Hz", kHz}, p.mocap_hz);
  }
};

class RateDivider {
 public:
  /// rate_hz >= 0, base_hz > 0 (Rates::validate checks every rate the loops use).
  RateDivider(int rate_hz = 1, int base_hz = 1) noexcept : rate_(rate_hz), base_(base_hz) {}
  /// True when the task runs at tick n >= 0: floor(n r / R) > floor((n - 1) r / R), or n = 0.
  /// Asked tick after tick (n, n + 1, ...; a repeat of the last n too), as every loop here does,
  /// it keeps the running remainder (n r) mod R instead of dividing: two 64-bit divisions per
  /// call were a fifth of a simulator tick. Any other n costs one division to find its place
  /// again. The answer is the same either way. The cache makes one divider unfit to share
  /// between threads, as the loops that own one are.
  [[nodiscard]] bool fires(std::int64_t n) const noexcept {
    if (n == last_n_) return last_fired_;
    if (n <= 0) return n == 0 || (n * rate_) / base_ != ((n - 1) * rate_) / base_;
    if (n != last_n_ + 1) rem_ = ((n - 1) * rate_) % base_;  // placed again at n - 1
    rem_ += rate_;  // now (n - 1) r mod R + r: floor(n r / R) moved iff it reaches R
    last_fired_ = rem_ >= base_;
    if (last_fired_) {
      rem_ -= base_;                     // enough for r <= R, every rate here
      if (rem_ >= base_) rem_ %= base_;  // r > R
    }
    last_n_ = n;
    return last_fired_;
  }
  /// Number of firings in ticks [0, n_ticks).
  [[nodiscard]] std::int64_t count(std::int64_t n_ticks) const noexcept {
    return n_ticks <= 0 ? 0 : 1 + ((n_ticks - 1) * rate_) / base_;
  }
  [[nodiscard]] int rate_hz() const noexcept { return static_cast<int>(rate_); }

 private:
  std::int64_t rate_;
  std::int64_t base_;
  mutable std::int64_t last_n_ = 0;  // the last n >= 1 answered (0: none yet)
  mutable std::int64_t rem_ = 0;     // (last_n_ r) mod R
  mutable bool last_fired_ = true;   // the answer for last_n_ (n = 0 fires)
};

}  // namespace supertwist::sim
