// Several plants' steps in lock-step, one vehicle per SIMD lane: structure of arrays, each state
// component an Eigen array of kPlantLanes values. Each lane's arithmetic is QuadrotorModel::step's,
// operation for operation and in the same order (the motor lag's exact solution, the wrench at t,
// t + h/2 and t + h, RK4 on the rigid body, the quaternion renormalised), with its branches as
// selects; IEEE arithmetic and square roots round each lane as they round a scalar, so every lane
// ends bit for bit where step() would take it (tested for random states, inputs and vehicles).
// That identity needs the build not to contract a * b + c into fused multiply-adds differently in
// the two (it does not on the default x86-64 target, which has none).
//
// Lanes are independent vehicles (their own state, inputs, step length and constants); the batch
// pays off because a plant step is a chain of dependent operations, which the lanes share. Only
// vehicles with a diagonal inertia can be lanes (StepConstants::diagonal_inertia: every shipped
// vehicle); Simulator::advance_together steps any other alone.
#pragma once

#include <span>

#include "supertwist/sim/quadrotor_model.hpp"

namespace supertwist::sim {

/// Vehicles per batch: four, two SSE2 registers per operation, so that two chains interleave.
inline constexpr int kPlantLanes = 4;

/// One vehicle of a batch: its state (stepped in place) and what step() would be given.
struct PlantLane {
  State* x = nullptr;
  const PlantInput* u = nullptr;
  const QuadrotorModel::StepCoefficients* c = nullptr;
  const QuadrotorModel::StepConstants* k = nullptr;  ///< diagonal_inertia must hold.
};

/// Steps each lane as QuadrotorModel::step would, bit for bit, kPlantLanes at a time (a last,
/// partial batch computes its unused lanes and drops them). Each lane's state must be its own (no
/// two lanes the same State). Allocation-free.
void step_plants(std::span<const PlantLane> lanes) noexcept;

}  // namespace supertwist::sim
