#include "supertwist/sim/vehicle_params.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "supertwist/math/params_check.hpp"

namespace supertwist::sim {

void VehicleParams::validate() const {
  check::positive("sim.vehicle.mass", mass_kg);
  for (int i = 0; i < 3; ++i) {
    check::positive("sim.vehicle.inertia(diagonal)", inertia_kgm2(i, i));
    for (int j = 0; j < 3; ++j) check::finite("sim.vehicle.inertia", inertia_kgm2(i, j));
  }
  const Scalar asym = (inertia_kgm2 - inertia_kgm2.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-12 * inertia_kgm2.cwiseAbs().maxCoeff()) {
    check::fail("sim.vehicle.inertia(asymmetry)", asym, "must be symmetric");
  }
  if (Eigen::LLT<Mat3>(inertia_kgm2).info() != Eigen::Success) {
    check::fail("sim.vehicle.inertia(min eigenvalue)",
                Eigen::SelfAdjointEigenSolver<Mat3>(inertia_kgm2).eigenvalues().minCoeff(),
                "must be positive definite");
  }
  check::positive("sim.vehicle.arm_length", arm_length_m);
  check::positive("sim.vehicle.max_thrust_per_motor", max_thrust_per_motor_N);
  check::positive("sim.vehicle.motor_time_constant", motor_time_constant_s);
  check::non_negative("sim.vehicle.yaw_moment_coefficient", yaw_moment_coefficient_m);
  check::in_range("sim.vehicle.thrust_model_factor", thrust_model_factor, 0.0, 1.0);
  check::non_negative("sim.vehicle.gravity", gravity);
  check::non_negative("sim.vehicle.c_lift", aero.c_lift);
  check::non_negative("sim.vehicle.c_drag", aero.c_drag);
}

}  // namespace supertwist::sim
