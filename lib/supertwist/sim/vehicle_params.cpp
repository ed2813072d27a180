#include "supertwist/sim/vehicle_params.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "supertwist/math/params_check.hpp"

namespace supertwist::sim {

const char* lift_law_name(LiftLaw law) noexcept {
  return law == LiftLaw::kHorizontal ? "horizontal" : "paper";
}

void VehicleParams::validate() const {
  fields::check_fields(*this);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (!std::isfinite(inertia_kgm2(i, j))) {
        throw fields::FieldError("vehicle.inertia", "has a non-finite off-diagonal term");
      }
    }
  }
  const Scalar asym = (inertia_kgm2 - inertia_kgm2.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-12 * inertia_kgm2.cwiseAbs().maxCoeff()) {
    throw fields::FieldError("vehicle.inertia",
                             "must be symmetric (asymmetry " + check::format_value(asym) + ")");
  }
  if (Eigen::LLT<Mat3>(inertia_kgm2).info() != Eigen::Success) {
    throw fields::FieldError(
        "vehicle.inertia",
        "must be positive definite (min eigenvalue " +
            check::format_value(
                Eigen::SelfAdjointEigenSolver<Mat3>(inertia_kgm2).eigenvalues().minCoeff()) +
            ")");
  }
  if (mass_kg * gravity >= max_total_thrust_N()) {
    throw fields::FieldError(kSection, "the four motors (" +
                                           check::format_value(max_total_thrust_N()) +
                                           " N) cannot lift the weight (" +
                                           check::format_value(mass_kg * gravity) + " N)");
  }
}

}  // namespace supertwist::sim
