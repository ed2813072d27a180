// Attitude controller in the style of PX4's multicopter attitude controller (mc_att_control): what
// PX4 runs after an offboard attitude setpoint, here producing the body-rate setpoint of the rate
// loop (rate_controller.hpp). Written for our frames (world ENU, body FLU); every step below is
// invariant under the change to PX4's NED/FRD, so the gains and limits are PX4's as they are.
//
// Given the attitude q (body -> world), the desired attitude q_d and a yaw-rate feed-forward r_ff
// (a world-frame yaw rate, PX4's yaw_sp_move_rate):
//   1. Reduced attitude (thrust direction first): the shortest world-frame rotation taking the
//      body z axis R(q) e_z to the desired one R(q_d) e_z, applied to q, gives q_red -- the
//      attitude with the right thrust direction and as little yaw change as possible. When the
//      two axes are (nearly) opposite that rotation is undefined and q_red = q_d.
//   2. Yaw weight: q_mix = q_red^-1 q_d is a rotation about the body z axis by an angle a; the
//      attitude aimed at is q_red rotated by yaw_weight * a (MC_YAW_WEIGHT, PX4 default 0.4), so
//      a large yaw error never takes authority from roll and pitch.
//   3. Error and rates: q_e = q^-1 q_aim (canonical, w >= 0), e = 2 vec(q_e) (sin(angle/2) times
//      the axis, doubled), omega_sp = K e with K = [MC_ROLL_P, MC_PITCH_P, MC_YAW_P / yaw_weight]
//      (the yaw gain is divided by the weight, as PX4 does, so that a pure yaw error is corrected
//      at MC_YAW_P; not divided when the weight is below 1e-4).
//   4. Feed-forward: omega_sp += r_ff R(q)^T e_z (the world yaw rate seen in the body).
//   5. Limits: each axis clamped to MC_ROLLRATE_MAX, MC_PITCHRATE_MAX, MC_YAWRATE_MAX.
// PX4's defaults (PX4 1.12-1.15, the paper's PX4 1.12): MC_ROLL_P = MC_PITCH_P = 6.5 1/s,
// MC_YAW_P = 2.8 1/s, MC_YAW_WEIGHT = 0.4, MC_ROLLRATE_MAX = MC_PITCHRATE_MAX = 220 deg/s,
// MC_YAWRATE_MAX = 200 deg/s. (Later PX4 versions lowered MC_ROLL_P and MC_PITCH_P to 4.0 and put
// a reference model in front of this law; that model is not simulated here.)
//
// The controller has no state. Allocation-free; the output is finite for any finite input. A
// non-finite or zero attitude returns zero rates; a non-finite feed-forward is ignored, as PX4
// ignores a NaN yaw_sp_move_rate.
#pragma once

#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::sim {

struct AttitudeControllerParams {
  /// P [1/s]: desired body rate per radian of error (PX4 MC_ROLL_P, MC_PITCH_P, MC_YAW_P),
  /// in [0, 12] as PX4 allows.
  Vec3 p_gain{6.5, 6.5, 2.8};
  /// Yaw weight in [0, 1] (PX4 MC_YAW_WEIGHT): the fraction of a yaw error corrected together
  /// with the thrust direction.
  Scalar yaw_weight = 0.4;
  /// Rate limits [rad/s], written in deg/s (PX4 MC_ROLLRATE_MAX, MC_PITCHRATE_MAX,
  /// MC_YAWRATE_MAX), in (0, 1800] deg/s.
  Vec3 rate_max_radps{220.0 * kPi / 180.0, 220.0 * kPi / 180.0, 200.0 * kPi / 180.0};
  void validate() const;  ///< The table; throws fields::FieldError ("attitude_controller.p[2]").

  static constexpr const char* kSection = "attitude_controller";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"p", "1/s", Range::non_negative(12.0)}, p.p_gain);
    v(Field{"yaw_weight", "", Range::closed(0.0, 1.0)}, p.yaw_weight);
    v(Field{"rate_max_deg", "deg/s", Range::positive(1800.0), fields::kDegree}, p.rate_max_radps);
  }
};

class AttitudeController {
 public:
  explicit AttitudeController(const AttitudeControllerParams& p = {});

  /// The body-rate setpoint [rad/s, body FLU] that turns attitude q_WB (body FLU -> world ENU)
  /// towards q_WB_d, with the world-frame yaw-rate feed-forward yaw_rate_ff [rad/s, about world
  /// z up]. Neither quaternion needs to be normalised.
  [[nodiscard]] Vec3 update(const Quat& q_WB, const Quat& q_WB_d,
                            Scalar yaw_rate_ff) const noexcept;

  [[nodiscard]] const AttitudeControllerParams& params() const noexcept { return p_; }

 private:
  AttitudeControllerParams p_;
  Vec3 gain_;  ///< p_gain with the yaw gain divided by the yaw weight
};

}  // namespace supertwist::sim
