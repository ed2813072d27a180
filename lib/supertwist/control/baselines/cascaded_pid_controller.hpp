// Baseline: the multicopter position controller PX4 users fly today (mc_pos_control's
// PositionControl + mc_att_control's attitude P), on the same simulator and inner loop:
//   v_sp  = v_d + K_pos (x_d - x)                          (P on position, velocity limits)
//   a_sp  = a_d + K_p e_v + K_i ∫e_v - K_d d(v)/dt          (PID on velocity, e_v = v_sp - v,
//                                                           D on the low-passed acceleration)
//   thrust direction b = normalise(a_sp,x, a_sp,y, g), tilt-limited; collective thrust
//   T = (a_sp,z + g) * hover_thrust / g / b_z                (PX4's hover-thrust normalisation)
//   omega_d = 2 K_att sign(q_e,w) q_e,xyz, q_e = q^-1 q_d   (attitude P, PX4 MC_*_P)
// Anti-windup as PX4: the vertical integrator stops while the thrust is saturated in the direction
// of the error, the horizontal ones while the tilt limit is active; all are bounded.
// Default gains are PX4's shipped defaults (v1.12-1.14): MPC_XY_P 0.95, MPC_Z_P 1.0,
// MPC_XY_VEL_P_ACC 1.8, _I_ACC 0.4, _D_ACC 0.2, MPC_Z_VEL_P_ACC 4.0, _I_ACC 2.0, _D_ACC 0,
// MPC_TILTMAX_AIR 45 deg, MPC_VELD_LP 5 Hz, MC_ROLL_P = MC_PITCH_P 6.5, MC_YAW_P 2.8.
#pragma once

#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/math/field_table.hpp"

namespace supertwist::control {

struct CascadedPidParams {
  Vec3 pos_p{0.95, 0.95, 1.0};                 ///< [1/s] MPC_XY_P, MPC_Z_P, >= 0.
  Vec3 vel_p{1.8, 1.8, 4.0};                   ///< [1/s] MPC_XY_VEL_P_ACC, MPC_Z_VEL_P_ACC, >= 0.
  Vec3 vel_i{0.4, 0.4, 2.0};                   ///< [1/s^2] MPC_XY_VEL_I_ACC, MPC_Z_VEL_I_ACC, >= 0.
  Vec3 vel_d{0.2, 0.2, 0.0};                   ///< [-] MPC_XY_VEL_D_ACC, MPC_Z_VEL_D_ACC, >= 0.
  Vec3 att_p{6.5, 6.5, 2.8};                   ///< [1/s] MC_ROLL_P, MC_PITCH_P, MC_YAW_P, >= 0.
  Scalar max_vel_xy = 12.0;                    ///< [m/s] MPC_XY_VEL_MAX, > 0.
  Scalar max_vel_up = 3.0;                     ///< [m/s] MPC_Z_VEL_MAX_UP, > 0.
  Scalar max_vel_down = 1.5;                   ///< [m/s] MPC_Z_VEL_MAX_DN, > 0.
  Scalar max_tilt_rad = 45.0 * kPi / 180.0;    ///< MPC_TILTMAX_AIR, (0, pi/2).
  Scalar vel_deriv_cutoff_hz = 5.0;            ///< MPC_VELD_LP [Hz], > 0.
  Scalar integral_limit = 5.0;                 ///< |∫e_v| term bound [m/s^2], > 0.
  Scalar max_body_rate = 220.0 * kPi / 180.0;  ///< [rad/s], > 0.
  void validate() const;  ///< The table; throws fields::FieldError ("pid.max_tilt_deg").

  static constexpr const char* kSection = "pid";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range, fields::kDegree;
    v(Field{"pos_p", "1/s", Range::non_negative(1e3)}, p.pos_p);
    v(Field{"vel_p", "1/s", Range::non_negative(1e3)}, p.vel_p);
    v(Field{"vel_i", "1/s^2", Range::non_negative(1e3)}, p.vel_i);
    v(Field{"vel_d", "", Range::non_negative(1e3)}, p.vel_d);
    v(Field{"att_p", "1/s", Range::non_negative(1e3)}, p.att_p);
    v(Field{"max_vel_xy", "m/s", Range::positive(1e3)}, p.max_vel_xy);
    v(Field{"max_vel_up", "m/s", Range::positive(1e3)}, p.max_vel_up);
    v(Field{"max_vel_down", "m/s", Range::positive(1e3)}, p.max_vel_down);
    v(Field{"max_tilt_deg", "deg", Range::positive(89.9), kDegree}, p.max_tilt_rad);
    v(Field{"vel_deriv_cutoff", "Hz", Range::positive(1e4)}, p.vel_deriv_cutoff_hz);
    v(Field{"integral_limit", "m/s^2", Range::positive(1e3)}, p.integral_limit);
    v(Field{"max_body_rate_deg", "deg/s", Range::positive(1e5), kDegree}, p.max_body_rate);
  }
};

class CascadedPidController final : public OuterLoopController {
 public:
  /// `params.model` and `params.normalizer` of the shared controller configuration are used;
  /// the rest of `shared` (observer, STC gains) is ignored.
  CascadedPidController(const FaultTolerantControllerParams& shared, const CascadedPidParams& p);
  void reset() noexcept override;
  using OuterLoopController::update;
  bool update(const Measurement& y, const TrajectoryPoint& ref, bool compensation,
              Scalar dt) noexcept override;
  [[nodiscard]] const Command& command() const noexcept override { return cmd_; }
  [[nodiscard]] const ThrustNormalizer& normalizer() const noexcept override { return normalizer_; }
  [[nodiscard]] bool estimates_thrust_loss() const noexcept override { return false; }
  [[nodiscard]] ControllerKind kind() const noexcept override {
    return ControllerKind::kCascadedPid;
  }
  [[nodiscard]] const Vec3& integral() const noexcept { return integral_; }

 private:
  VehicleModel model_;
  CascadedPidParams p_;
  ThrustNormalizer normalizer_;
  Command cmd_{};
  Vec3 integral_ = Vec3::Zero();
  Vec3 prev_v_ = Vec3::Zero();
  Vec3 accel_filtered_ = Vec3::Zero();
  bool has_prev_ = false;
  Scalar tan_max_tilt_;
};

}  // namespace supertwist::control
