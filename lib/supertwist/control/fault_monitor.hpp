// Deciding from the thrust-loss estimate: a fault alarm that does not cry wolf, and a thrust-margin
// failsafe that lands the vehicle before the loss wins. Both watch the observer's estimate f̂_loss
// (either design) once per controller step; neither changes what the controller computes. The
// simulator's closed loop and the PX4 bridge run the same two classes.
//
// ---- The alarm (FaultAlarm, scenario section `alarm`) ------------------------------------------
// The signal is the loss as a fraction of the hover thrust, u = f̂_loss / (M g) (M, g the model's),
// low-passed with time constant `filter`: y. A fault is a *change* of it:
//   baseline  b    y low-passed with time constant `baseline` (20 s): what the vehicle loses
//   anyway,
//                  slowly (a battery's sag, a hover thrust a few percent off), is not a fault;
//   change    d  = y - b;
//   noise     σ    the RMS of y about its own 1 s mean (y - m, m = y low-passed over `noise_band`),
//                  averaged over `noise_window` (10 s): what turbulence and sensor noise make the
//                  estimate do from one second to the next;
//   threshold τ  = max(threshold, noise_factor σ): the fixed threshold in quiet air, raised in
//                  turbulence so that the alarm's false-alarm rate stays low whatever the air does
//                  (a constant-false-alarm-rate detector). The README's table gives the trade-off.
// It is raised (a detection: fault_detected, with the time and the size d) when d > τ for `confirm`
// seconds in a row, and clears when d < clear τ (hysteresis) for `clear_time` seconds in a row.
// While it is raised, or a detection is being confirmed, b and σ hold: a fault that lasts is not
// learnt as the new normal, and its onset does not raise the noise. The RMS leaves out the steps
// whose |y - m| exceeds τ (a step of the loss is not noise). During the first `warmup` seconds
// after a reset b and σ are running means (so that they start from what the vehicle does, not from
// 0), and nothing is detected. A loss that falls (the fault going away) is not a detection; a
// thrust gain is not a loss.
//
// ---- The thrust-margin failsafe (ThrustMarginMonitor, scenario section `failsafe`) -------------
// The thrust still available above what hovering needs, as a fraction of the hover thrust:
//   margin = (F_max (1 - Δk̂) - M g) / (M g),   Δk̂ = f̂_loss / f_th  low-passed over `filter`,
// with F_max the largest thrust the controller may command (the normaliser's thrust.max in
// newtons). The loss is taken as a loss of effectiveness (a fraction of every thrust): of the two
// readings of the estimate (a fraction, or a fixed number of newtons) it leaves less thrust at full
// throttle, so the margin is never the optimistic one. When the margin has been below
// `thrust_margin` for `confirm` seconds the failsafe triggers, once, and stays triggered:
//   reason "thrust_margin"       margin >= hover_reserve: a controlled land at `land_speed`;
//   reason "hover_out_of_reach"  margin < hover_reserve (hovering is, or is about to be, out of
//                                reach): descend at the fastest speed the thrust above hover can
//                                still stop before the ground, v(h) = min(max_descent_speed,
//                                sqrt(land_speed^2 + 2 braking a h)), a = margin g (the
//                                deceleration the remaining thrust gives, 0 when none is left) and
//                                h the height above the ground: the sooner down, the less the loss
//                                can still grow on the way.
// The reason of a triggered failsafe moves from thrust_margin to hover_out_of_reach if the margin
// keeps falling (never back). The landing itself is the caller's (experiment::ClosedLoop, the
// bridge): x, y held where it triggered, z_d descending at descent_speed(), compensation on.
//
// Both are allocation-free per step and ignore a non-finite input (the step is skipped).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>

#include "supertwist/control/measurement.hpp"
#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

struct AlarmParams {
  bool enabled = true;
  Scalar threshold = 0.05;       ///< Least change of the loss that raises it [-, of M g].
  Scalar noise_factor = 10.0;    ///< tau >= noise_factor sigma [-].
  Scalar confirm_s = 0.1;        ///< d > tau this long [s].
  Scalar clear = 0.5;            ///< Clears below clear tau [-], in (0, 1].
  Scalar clear_time_s = 1.0;     ///< ... this long [s].
  Scalar filter_s = 0.05;        ///< Low-pass of u [s].
  Scalar baseline_s = 20.0;      ///< Time constant of the baseline b [s].
  Scalar noise_band_s = 1.0;     ///< The mean m the noise is measured about [s].
  Scalar noise_window_s = 10.0;  ///< The RMS's averaging time [s].
  Scalar warmup_s = 2.0;         ///< Nothing detected this long after a reset [s].
  void validate() const;         ///< The table, plus noise_band < noise_window. Throws FieldError.

  static constexpr const char* kSection = "alarm";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"enabled", "", {}}, p.enabled);
    v(Field{"threshold", "", Range::closed(1e-3, 10.0)}, p.threshold);
    v(Field{"noise_factor", "", Range::closed(0.0, 100.0)}, p.noise_factor);
    v(Field{"confirm", "s", Range::closed(0.0, 60.0)}, p.confirm_s);
    v(Field{"clear", "", Range::closed(0.01, 1.0)}, p.clear);
    v(Field{"clear_time", "s", Range::closed(0.0, 600.0)}, p.clear_time_s);
    v(Field{"filter", "s", Range::closed(0.0, 10.0)}, p.filter_s);
    v(Field{"baseline", "s", Range::closed(0.1, 1e5)}, p.baseline_s);
    v(Field{"noise_band", "s", Range::closed(0.01, 100.0)}, p.noise_band_s);
    v(Field{"noise_window", "s", Range::closed(0.1, 1e4)}, p.noise_window_s);
    v(Field{"warmup", "s", Range::closed(0.0, 600.0)}, p.warmup_s);
  }
};

/// What the alarm says after a step.
struct AlarmState {
  bool raised = false;
  /// This step raised it (a detection); `size` is then d, the change it detected [-, of M g].
  bool detected = false;
  bool cleared = false;          ///< This step cleared it.
  Scalar size = 0.0;             ///< d at the last detection [-].
  Scalar change = 0.0;           ///< d now [-].
  Scalar threshold = 0.0;        ///< tau now [-].
  Scalar noise = 0.0;            ///< sigma now [-].
  std::uint32_t detections = 0;  ///< Since the reset.
};

class FaultAlarm {
 public:
  /// hover_thrust_N = M g of the model (> 0). Throws std::invalid_argument on bad parameters.
  FaultAlarm(const AlarmParams& p, Scalar hover_thrust_N);
  void reset() noexcept;
  /// One controller step of dt [s] with the estimate f̂_loss [N]. Returns the state (also state()).
  const AlarmState& update(Scalar f_loss_hat_N, Scalar dt) noexcept;
  [[nodiscard]] const AlarmState& state() const noexcept { return s_; }
  [[nodiscard]] const AlarmParams& params() const noexcept { return p_; }

 private:
  AlarmParams p_;
  Scalar hover_N_;
  AlarmState s_{};
  Scalar elapsed_ = 0.0;
  bool started_ = false;
  Scalar y_ = 0.0, b_ = 0.0, m_ = 0.0, var_ = 0.0;
  Scalar above_s_ = 0.0, below_s_ = 0.0;
};

struct FailsafeParams {
  bool enabled = true;
  /// Land when the thrust left above hover falls below this fraction of the hover thrust [-]:
  /// 1 = a thrust-to-weight ratio of 2, the least a multirotor is commonly flown with.
  Scalar thrust_margin = 1.0;
  Scalar hover_reserve = 0.25;  ///< Below this margin: the stopping descent [-], < thrust_margin.
  Scalar confirm_s = 1.0;       ///< The margin below thrust_margin this long [s].
  Scalar filter_s = 2.0;        ///< Low-pass of Δk̂ [s]: a downdraft is not a lost motor.
  Scalar land_speed_mps = 0.5;  ///< The controlled descent [m/s].
  Scalar max_descent_speed_mps = 3.0;  ///< The stopping descent's cap [m/s], >= land_speed.
  Scalar braking = 0.5;   ///< The part of the remaining deceleration the descent plans with [-].
  void validate() const;  ///< The table, plus the orderings above. Throws FieldError.

  static constexpr const char* kSection = "failsafe";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"enabled", "", {}}, p.enabled);
    v(Field{"thrust_margin", "", Range::closed(0.0, 10.0)}, p.thrust_margin);
    v(Field{"hover_reserve", "", Range::closed(0.0, 10.0)}, p.hover_reserve);
    v(Field{"confirm", "s", Range::closed(0.0, 60.0)}, p.confirm_s);
    v(Field{"filter", "s", Range::closed(0.0, 60.0)}, p.filter_s);
    v(Field{"land_speed", "m/s", Range::closed(0.05, 10.0)}, p.land_speed_mps);
    v(Field{"max_descent_speed", "m/s", Range::closed(0.05, 20.0)}, p.max_descent_speed_mps);
    v(Field{"braking", "", Range::closed(0.01, 1.0)}, p.braking);
  }
};

/// A landing's z_d stops this far below the ground, so that the descent pushes on until the vehicle
/// is down [m] (the failsafe's descent in the simulator, every controlled land of the bridge).
inline constexpr Scalar kDescentTargetBelowGroundM = 0.3;

/// One step of a descent: z_d moves `speed` x dt [m/s, s] down to z_floor, v_d is -speed until it
/// gets there (then 0), the acceleration 0; x, y and yaw stay. Allocation-free.
inline void descend(TrajectoryPoint& ref, Scalar speed, Scalar z_floor, Scalar dt) noexcept {
  ref.position.z() = std::max(z_floor, ref.position.z() - speed * dt);
  ref.velocity = Vec3(0.0, 0.0, ref.position.z() > z_floor ? -speed : 0.0);
  ref.acceleration = Vec3::Zero();
}

enum class FailsafeReason : std::uint8_t { kNone, kThrustMargin, kHoverOutOfReach };
/// "none", "thrust_margin", "hover_out_of_reach".
const char* failsafe_reason_name(FailsafeReason r) noexcept;

class ThrustMarginMonitor {
 public:
  /// hover_thrust_N = M g (> 0), max_thrust_N = the largest thrust commanded (> 0), gravity = the
  /// model's g [m/s^2] (> 0).
  ThrustMarginMonitor(const FailsafeParams& p, Scalar hover_thrust_N, Scalar max_thrust_N,
                      Scalar gravity = kGravity);
  void reset() noexcept;
  /// One controller step of dt [s] with the estimate and the thrust computed [N]. True on the step
  /// that triggers it (once, unless disabled).
  bool update(Scalar f_loss_hat_N, Scalar f_th_N, Scalar dt) noexcept;
  /// The new limit after a hover calibration changed what thrust.max stands for [N].
  void set_max_thrust(Scalar max_thrust_N) noexcept { max_N_ = max_thrust_N; }
  [[nodiscard]] bool triggered() const noexcept { return reason_ != FailsafeReason::kNone; }
  [[nodiscard]] FailsafeReason reason() const noexcept { return reason_; }
  [[nodiscard]] Scalar margin() const noexcept { return margin_; }  ///< Now [-]
  /// The descent speed at `height_m` above the ground (see the top of the file) [m/s].
  [[nodiscard]] Scalar descent_speed(Scalar height_m) const noexcept;
  [[nodiscard]] const FailsafeParams& params() const noexcept { return p_; }

 private:
  FailsafeParams p_;
  Scalar hover_N_, max_N_, gravity_;
  Scalar dk_ = 0.0;
  bool started_ = false;
  Scalar margin_ = std::numeric_limits<Scalar>::quiet_NaN();
  Scalar below_s_ = 0.0;
  FailsafeReason reason_ = FailsafeReason::kNone;
};

}  // namespace supertwist::control
