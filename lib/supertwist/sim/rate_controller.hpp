// Body-rate controller in the style of PX4's (src/lib/rate_control): what PX4 runs after an
// offboard body-rate setpoint, here producing normalised torques for the mixer.
//
//   e = omega_sp - omega
//   tau = K ( P e - D d(omega)/dt|_filtered + FF omega_sp ) + I_state,  clamped to [-1, 1]
//   I_state += K I e dt,  |I_state| <= i_limit, and not in the direction of a mixer saturation
//     (anti-windup), with PX4's reduction of the I gain for large errors
//     i_factor = max(0, 1 - (e / 400 deg/s)^2).
// The D term acts on the measured rate only (no derivative kick on setpoint steps); its
// derivative is low-passed (first order, d_cutoff_hz), like PX4's IMU_DGYRO_CUTOFF.
//
// Default gains. Roll/pitch: PX4's shipped defaults P 0.15, I 0.2, D 0.003, FF 0, K 1, I limit 0.3.
// With the default vehicle one unit of normalised roll torque is 1.75 N m (625 rad/s^2), so with
// the 25 ms motor lag the loop is about tau s^2 + (1 + 625 D) s + 625 P = 0: omega_n = 61 rad/s,
// zeta = 0.9; simulated step: 3.4 % overshoot, inside +-5 % after 0.068 s (the I term leaves a
// slow 2-5 % tail). Yaw: PX4's default (P 0.2, D 0) settles only in 0.21 s here, because one unit
// of yaw torque is just 0.45 N m (90 rad/s^2); P 0.4 (PX4 range 0-0.6), D 0.005, I 0.1 gives
// 1.9 % overshoot and +-5 % after 0.087 s. FF stays 0: the rate plant has no damping, so a
// feed-forward torque would make the rate overshoot permanently.
#pragma once

#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"
#include "supertwist/sim/mixer.hpp"

namespace supertwist::sim {

struct RateControllerParams {
  Vec3 p_gain{0.15, 0.15,
              0.4};  ///< P [1/(rad/s)] (PX4 MC_ROLLRATE_P, MC_PITCHRATE_P, MC_YAWRATE_P), >= 0.
  Vec3 i_gain{0.2, 0.2, 0.1};        ///< I [1/rad] (PX4 MC_*RATE_I), >= 0.
  Vec3 d_gain{0.003, 0.003, 0.005};  ///< D [s/rad] (PX4 MC_*RATE_D), >= 0.
  Vec3 ff_gain{0.0, 0.0, 0.0};       ///< Feed-forward [1/(rad/s)] (PX4 MC_*RATE_FF), >= 0.
  Vec3 k_gain{1.0, 1.0, 1.0};        ///< Overall gain K (PX4 MC_*RATE_K), > 0.
  Vec3 i_limit{0.3, 0.3, 0.3};       ///< |I_state| limit (PX4 MC_RR_INT_LIM etc.), >= 0.
  Scalar d_cutoff_hz = 30.0;         ///< D-term low-pass cutoff [Hz] (PX4 IMU_DGYRO_CUTOFF), > 0.
  void validate() const;  ///< The table; throws fields::FieldError ("rate_controller.k[2]").

  static constexpr const char* kSection = "rate_controller";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"p", "1/(rad/s)", Range::non_negative(100.0)}, p.p_gain);
    v(Field{"i", "1/rad", Range::non_negative(100.0)}, p.i_gain);
    v(Field{"d", "s/rad", Range::non_negative(100.0)}, p.d_gain);
    v(Field{"ff", "1/(rad/s)", Range::non_negative(100.0)}, p.ff_gain);
    v(Field{"k", "", Range::positive(100.0)}, p.k_gain);
    v(Field{"i_limit", "", Range::non_negative(1.0)}, p.i_limit);
    v(Field{"d_cutoff", "Hz", Range::positive(1e9)}, p.d_cutoff_hz);
  }
};

class RateController {
 public:
  explicit RateController(const RateControllerParams& p = {});

  void reset() noexcept;
  /// One step: setpoint and measured rates [rad/s], dt [s] > 0, the mixer's saturation flags of
  /// the previous step for anti-windup. Returns the normalised torques in [-1, 1].
  /// A non-finite input or dt leaves the state untouched and returns zero torque.
  const Vec3& update(const Vec3& omega_sp, const Vec3& omega, Scalar dt,
                     const MixerOutput* saturation = nullptr) noexcept;

  [[nodiscard]] const Vec3& torque() const noexcept { return torque_; }
  [[nodiscard]] const Vec3& integrator() const noexcept { return integral_; }
  [[nodiscard]] const RateControllerParams& params() const noexcept { return p_; }

 private:
  RateControllerParams p_;
  Vec3 integral_ = Vec3::Zero();
  Vec3 prev_omega_ = Vec3::Zero();
  Vec3 d_filtered_ = Vec3::Zero();
  Vec3 torque_ = Vec3::Zero();
  bool has_prev_ = false;
  Scalar cached_dt_ = -1.0;
  Scalar lpf_alpha_ = 1.0;
};

}  // namespace supertwist::sim
