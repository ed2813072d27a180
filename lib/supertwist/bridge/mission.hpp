// What the bridge flies: the mission, in the terms of the controller on the companion computer,
// with nothing from the simulator. `supertwist fly` builds it from a scenario
// (apps/supertwist/fly_command.cpp); the scenario's vehicle, sensors, aerodynamics, motor faults,
// initial state and seed describe a simulated plant and are not used.
//   trajectory      x_d(t), psi_d(t): absolute positions in the vehicle's local frame (ENU) [m];
//   controller      which outer-loop controller flies (stc-sto, stc-only, cascaded-pid,
//                   inertial-sto) and its parameters: FaultTolerantControllerParams (the vehicle
//                   model M, g, ... the controller believes, the observer, the STC gains, the
//                   thrust normaliser) and CascadedPidParams (the baseline's gains);
//   fault           the paper's thrust loss injected at the command, f_loss(t) on the schedule,
//                   and the window in which the observer's estimate is compensated;
//   controller_hz   the controller rate (one bridge step per period);
//   duration_s      the mission length [s] (OffboardBridgeParams::duration_s overrides it);
//   alarm, failsafe the fault alarm and the thrust-margin failsafe on the observer's estimate.
// The additive fault f_loss = M a(t) is sized with the model's mass M (controller.model.mass_kg):
// what the controller believes. A real vehicle's true mass is unknown to the bridge; in the
// simulator (`run`) the same fault is sized with the simulated plant's mass, which a scenario may
// set apart from the model's.
#pragma once

#include <memory>
#include <string>

#include "supertwist/control/baselines/cascaded_pid_controller.hpp"
#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/control/fault_monitor.hpp"
#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/control/reference/trajectory.hpp"
#include "supertwist/fault/fault_profile.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::bridge {

struct Mission {
  std::string name = "mission";  ///< For the events ("mission started: 20.0 s of NAME").
  std::shared_ptr<const control::Trajectory> trajectory;  ///< Required.
  control::ControllerKind controller_kind = control::ControllerKind::kStcSto;
  control::FaultTolerantControllerParams controller;  ///< The model the controller believes.
  control::CascadedPidParams pid;                     ///< Gains of the cascaded-pid baseline.
  fault::ThrustFault fault;                           ///< Injected at the command. Default none.
  fault::CompensationWindow compensation;             ///< Paper: on from 0 s until 30 s.
  /// The fault alarm and the thrust-margin failsafe (control/fault_monitor.hpp), for a controller
  /// with a thrust-loss observer. The failsafe's controlled descent is the bridge's land_speed.
  control::AlarmParams alarm;
  control::FailsafeParams failsafe;
  /// Send attitude setpoints (SET_ATTITUDE_TARGET with the attitude, PX4's attitude controller
  /// closes the loop on it) instead of body rates (scenario key `setpoint: attitude`).
  bool attitude_setpoints = false;
  int controller_hz = 200;   ///< [Hz], in [1, 1000].
  Scalar duration_s = 60.0;  ///< [s], in (0, 1e6).
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
  /// The mass the additive fault is sized with: the model's M [kg] (see the top of this file).
  [[nodiscard]] Scalar fault_mass_kg() const noexcept { return controller.model.mass_kg; }
};

}  // namespace supertwist::bridge
