// One log row (flight_log.hpp) from what a controller step saw and did: the state it flew on
// (world frame ENU, Euler angles (2a), body rates), the reference and the controller's command,
// plus what went out after the fault injection. e = x - x_d. Shared by the simulator's closed loop
// (experiment/closed_loop.hpp: the true plant state) and the PX4 bridge
// (bridge/offboard_bridge.hpp: the vehicle's state as received), so that `run` and `fly` write the
// same columns the same way.
#pragma once

#include "supertwist/control/measurement.hpp"
#include "supertwist/math/types.hpp"
#include "supertwist/record/flight_log.hpp"

namespace supertwist::record {

/// t [s]; x_W [m], v_W [m/s], euler [rad], omega_B [rad/s]; throttle in [0, 1] after the fault;
/// f_loss [N] the loss injected; the flags (alarm: the fault alarm is raised) as 0 / 1.
/// Allocation-free.
[[nodiscard]] LogRow make_log_row(Scalar t, const Vec3& x_W, const Vec3& v_W, const Vec3& euler,
                                  const Vec3& omega_B, const control::TrajectoryPoint& ref,
                                  const control::Command& cmd, Scalar throttle, Scalar f_loss,
                                  bool fault_active, bool comp_active, bool alarm) noexcept;

}  // namespace supertwist::record
