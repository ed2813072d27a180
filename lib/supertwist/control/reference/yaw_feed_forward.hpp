// The yaw-rate feed-forward of an attitude setpoint (PX4's yaw_sp_move_rate): the reference's yaw
// rate, psi_d's change since the last controller period (wrapped) over the time between the two,
// within PX4's MC_YAWRATE_MAX. TrajectoryPoint carries no yaw rate; every shipped trajectory holds
// its yaw, so it is 0 there. The controller's omega_d is not the feed-forward: its yaw part is
// feedback on the attitude error, which the vehicle's attitude controller closes itself. Both the
// in-process closed loop and the MAVLink bridge send it.
#pragma once

#include <algorithm>

#include "supertwist/math/scalar_math.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

class YawFeedForward {
 public:
  /// PX4's MC_YAWRATE_MAX default, 200 deg/s [rad/s].
  static constexpr Scalar kMaxYawRate = 200.0 * kPi / 180.0;

  /// Forgets the last period: the next update() gives 0.
  void reset() noexcept { have_last_ = false; }

  /// The feed-forward for a period whose reference yaw is yaw_d [rad], dt_s [s] after the last
  /// one; 0 at the first period, when `consecutive` is false (a break: a hover, the pilot, a new
  /// phase in between) or when dt_s is not positive. Remembers yaw_d for the next period.
  [[nodiscard]] Scalar update(Scalar yaw_d, Scalar dt_s, bool consecutive = true) noexcept {
    const bool rate = have_last_ && consecutive && dt_s > 0.0;
    const Scalar r =
        rate ? std::clamp(math::wrap_pi(yaw_d - last_) / dt_s, -kMaxYawRate, kMaxYawRate) : 0.0;
    last_ = yaw_d;
    have_last_ = true;
    return r;
  }

 private:
  Scalar last_ = 0.0;
  bool have_last_ = false;
};

}  // namespace supertwist::control
