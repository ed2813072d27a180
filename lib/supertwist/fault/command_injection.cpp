#include "supertwist/fault/command_injection.hpp"

namespace supertwist::fault {

InjectedCommand inject_command_fault(const ThrustFault& fault, Scalar t,
                                     const control::Command& cmd,
                                     const control::ThrustNormalizer& normalizer,
                                     Scalar sizing_mass_kg) noexcept {
  InjectedCommand out;
  out.f_loss_N = fault.loss_N(t, cmd.f_th_N, sizing_mass_kg);
  out.throttle = normalizer.normalize(cmd.f_th_N - out.f_loss_N);
  return out;
}

}  // namespace supertwist::fault
