// PX4-like X-frame mixer: normalised collective thrust T in [0, 1] and normalised torques
// tau = [roll, pitch, yaw] in [-1, 1] -> four throttles in [0, 1].
//
// It works in relative thrust t_i = F_i / F_max (PX4's control allocation does the same):
//   t_i = T + 0.7071 (sy_i roll - sx_i pitch) + s_i yaw
// with the motor signs of quadrotor_model.hpp (sy_i = sign y_i, sx_i = sign x_i, s_i the yaw sign).
// The 1/sqrt(2) roll/pitch columns are PX4's normalisation of the X-frame effectiveness
// (ControlAllocationPseudoInverse::normalizeControlAllocationMatrix); yaw columns are +-1.
// Saturation, in PX4's order of priority (roll/pitch first, yaw last):
//   1. roll/pitch only: if their spread max_i - min_i exceeds 1 they are scaled down to fit;
//   2. the collective is shifted (down when a motor is above 1, up when one is below 0) so that
//      every t_i fits in [0, 1] -- roll/pitch authority is kept at the cost of thrust, as PX4's
//      airmode does;
//   3. yaw is added, clipped to the headroom the motors still have (it never changes the
//      collective, since sum_i s_i = 0, and never takes authority from roll/pitch).
// Then the inverse thrust curve (PX4 THR_MDL_FAC) maps t_i to throttle u_i, so that the
// collective thrust in newtons is linear in T: F = 4 F_max T when nothing saturates. The motors
// deliver F_max curve(u_i) = F_max t_i, so the simulator commands that and MixerOutput computes
// the throttles only when asked (throttle()). Throttles are always in [0, 1]; a non-finite input
// gives zero throttle.
#pragma once

#include "supertwist/math/types.hpp"

namespace supertwist::sim {

struct MixerOutput {
  Vec4 rel_thrust = Vec4::Zero();    ///< t_i in [0, 1] after desaturation.
  Scalar thrust_model_factor = 0.0;  ///< The mixer's f (PX4 THR_MDL_FAC).
  Scalar collective = 0.0;           ///< Collective relative thrust actually allocated [0, 1].
  Vec3 allocated = Vec3::Zero();     ///< Torques actually allocated (after scaling/clipping).
  /// Per axis: saturated in the positive / negative direction (for rate-loop anti-windup).
  Eigen::Matrix<bool, 3, 1> saturated_positive = Eigen::Matrix<bool, 3, 1>::Constant(false);
  Eigen::Matrix<bool, 3, 1> saturated_negative = Eigen::Matrix<bool, 3, 1>::Constant(false);
  /// u_i in [0, 1], to the motors: inverse_thrust_curve() of each t_i, bit for bit (four lanes).
  [[nodiscard]] Vec4 throttle() const noexcept;
};

class Mixer {
 public:
  /// thrust_model_factor: PX4 THR_MDL_FAC f in [0, 1].
  explicit Mixer(Scalar thrust_model_factor = 0.3);

  /// Mixes T [0..1] and normalised torques [-1..1]; inputs are clamped to their ranges first.
  const MixerOutput& mix(Scalar thrust, const Vec3& torque) noexcept;
  [[nodiscard]] const MixerOutput& output() const noexcept { return out_; }

 private:
  Scalar f_;
  MixerOutput out_{};
};

}  // namespace supertwist::sim
