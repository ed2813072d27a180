// The paper's fault at the command, shared by the simulator's closed loop and the PX4 bridge: the
// thrust the controller computed, f_th of (13a), is reduced by the loss of the fault schedule just
// before it is commanded (fault_profile.hpp),
//   f_loss = fault.loss_N(t, f_th, M),   throttle = normalize(f_th - f_loss).
// The controller (and its observer) keeps seeing f_th, never f_loss. Allocation-free.
#pragma once

#include "supertwist/control/measurement.hpp"
#include "supertwist/control/thrust_normalizer.hpp"
#include "supertwist/fault/fault_profile.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::fault {

struct InjectedCommand {
  Scalar f_loss_N = 0.0;  ///< Loss injected at the command [N].
  Scalar throttle = 0.0;  ///< Normalised thrust actually commanded [0, 1].
};

/// f_loss and the throttle commanded at time t [s] for the controller's command `cmd`, normalised
/// by `normalizer`; an additive fault is sized with sizing_mass_kg [kg] (fault_profile.hpp).
[[nodiscard]] InjectedCommand inject_command_fault(const ThrustFault& fault, Scalar t,
                                                   const control::Command& cmd,
                                                   const control::ThrustNormalizer& normalizer,
                                                   Scalar sizing_mass_kg) noexcept;

}  // namespace supertwist::fault
