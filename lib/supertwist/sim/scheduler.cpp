#include "supertwist/sim/scheduler.hpp"

#include "supertwist/math/params_check.hpp"

namespace supertwist::sim {

void Rates::validate() const {
  check::in_range("sim.rates.physics_hz", physics_hz, 1.0, 1e6);
  check::in_range("sim.rates.inner_loop_hz", inner_loop_hz, 1.0, physics_hz);
  check::in_range("sim.rates.controller_hz", controller_hz, 1.0, physics_hz);
  check::in_range("sim.rates.mocap_hz", mocap_hz, 1.0, physics_hz);
}

}  // namespace supertwist::sim
