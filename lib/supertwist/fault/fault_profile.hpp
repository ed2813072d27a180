// Fault injection of the paper (Section IV) and beyond it.
//
// As in the paper the thrust loss is injected *at the command*: at each controller step the thrust
// the controller computed, f_th of (13a), is reduced just before it is commanded,
//   f_cmd = f_th - f_loss(t),
// so that (1b) sees R [0, 0, f_th - f_loss]^T: the term R F_loss^B of (1b) enters only through the
// reduced command. Two kinds (docs/design.md, "Frames and units"):
//   additive       f_loss = M a(t)                (a given in m/s^2, paper: 1.0 m/s^2)
//   effectiveness  f_loss = Δk(t) f_th            (paper: Δk = 10 %)
// Both follow one trapezoid profile (abrupt = a short ramp, gradual = a long one):
//   value(t) = magnitude clamp(min((t - t0)/ramp, (t1 - t)/ramp), 0, 1)  for t in [t0, t1],
//   value(t) = 0 otherwise.
// The paper's gradual fault (window 15-45 s, ramp 15 s) rises 15-30 s and falls 30-45 s.
//
// Beyond the paper: a per-motor effectiveness loss, motor i delivering (1 - Δk_i(t)) of its thrust,
// applied in the plant; it breaks the paper's uniform-loss assumption (Assumption 1).
//
// M, the mass an additive fault is sized with, is the caller's: the simulated plant's in `run`
// (the paper's "1 m/s^2" of the vehicle), the controller's model in `fly` (a real vehicle's true
// mass is unknown). The true loss is for the logger only; the observer never sees it.
#pragma once

#include <array>

#include "supertwist/math/types.hpp"

namespace supertwist::fault {

/// Trapezoid time profile. Default: the paper's abrupt window (15-45 s, 0.1 s ramp), magnitude 0.
struct Profile {
  Scalar magnitude = 0.0;   ///< Plateau value (unit set by the user: m/s^2, or Δk in [0, 1]).
  Scalar t_start_s = 15.0;  ///< t0 [s], finite.
  Scalar t_end_s = 45.0;    ///< t1 [s], >= t0.
  Scalar ramp_s = 0.1;      ///< Ramp time [s], > 0 (the paper keeps df_loss/dt bounded).

  /// Abrupt fault: a short linear ramp (default 0.1 s) up at t0 and down before t1.
  static Profile abrupt(Scalar magnitude, Scalar t0, Scalar t1, Scalar ramp_s = 0.1) noexcept;
  /// Gradual fault: ramp up over ramp_s [s], hold, ramp down at the same rate.
  static Profile gradual(Scalar magnitude, Scalar t0, Scalar t1, Scalar ramp_s) noexcept;

  /// value(t) of the trapezoid formula above. Allocation-free.
  [[nodiscard]] Scalar value(Scalar t) const noexcept;
  /// True for t0 <= t < t1 and a non-zero magnitude.
  [[nodiscard]] bool active(Scalar t) const noexcept {
    return magnitude != 0.0 && t >= t_start_s && t < t_end_s;
  }
  /// Throws std::invalid_argument naming the scenario key: SECTION.start, .end, .ramp and
  /// SECTION.MAGNITUDE_KEY (the YAML names; the loader's ranges, which depend on the duration and
  /// the fault type, are stricter, so whatever it accepts passes here).
  void validate(const char* section, const char* magnitude_key = "magnitude") const;
};

enum class FaultType {
  kNone,           ///< No command fault.
  kAdditive,       ///< f_loss = M * value(t), value in m/s^2 (M: the sizing mass).
  kEffectiveness,  ///< f_loss = value(t) * f_th, value = Δk in [0, 1].
};

/// The paper's uniform thrust fault, injected at the command.
struct ThrustFault {
  FaultType type = FaultType::kNone;
  Profile profile;

  /// True loss f_loss [N] at time t [s] for the computed thrust f_th [N] and the mass an additive
  /// fault is sized with [kg] (see the top of this file).
  [[nodiscard]] Scalar loss_N(Scalar t, Scalar f_th_N, Scalar sizing_mass_kg) const noexcept;
  /// f_cmd = f_th - f_loss [N]: the thrust actually commanded.
  [[nodiscard]] Scalar inject(Scalar t, Scalar f_th_N, Scalar sizing_mass_kg) const noexcept {
    return f_th_N - loss_N(t, f_th_N, sizing_mass_kg);
  }
  [[nodiscard]] bool active(Scalar t) const noexcept {
    return type != FaultType::kNone && profile.active(t);
  }
  void validate() const;
};

/// When the controller adds the compensation terms of (13a). Paper: on from 0 s until 30 s.
struct CompensationWindow {
  Scalar t_on_s = 0.0;    ///< [s], finite.
  Scalar t_off_s = 30.0;  ///< [s], >= t_on_s; use +inf for "never off".
  [[nodiscard]] bool active(Scalar t) const noexcept { return t >= t_on_s && t < t_off_s; }
  void validate() const;
};

/// Per-motor effectiveness loss (beyond the paper): motor i delivers (1 - Δk_i(t)) of its thrust.
/// Motor order is the simulator's (PX4 quad X: 1 front-right, 2 rear-left, 3 front-left, 4
/// rear-right).
struct MotorFaults {
  std::array<Profile, 4> dk{};  ///< Δk_i profiles; magnitudes in [0, 1]. Default: none.

  /// True when any motor has a non-zero magnitude (lets the runner skip the evaluation).
  [[nodiscard]] bool any() const noexcept;
  /// (1 - Δk_i(t)) per motor, each in [0, 1].
  [[nodiscard]] Vec4 effectiveness(Scalar t) const noexcept;
  [[nodiscard]] bool active(Scalar t) const noexcept;
  void validate() const;
};

}  // namespace supertwist::fault
