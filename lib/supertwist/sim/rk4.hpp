// Fixed-step classical Runge-Kutta (RK4), separate from the physics (agilib style): any Model with
//   void derivative(const StateT& x, const Input& u, StateT& xdot) const
// is advanced by one step with the input held. Global error O(h^4): halving h divides it by ~16.
#pragma once

#include "supertwist/math/types.hpp"

namespace supertwist::sim {

template <typename Model, typename StateT, typename Input>
void rk4_step(const Model& model, StateT& x, const Input& u, Scalar h) noexcept {
  StateT k1, k2, k3, k4;
  model.derivative(x, u, k1);
  model.derivative(x + (0.5 * h) * k1, u, k2);
  model.derivative(x + (0.5 * h) * k2, u, k3);
  model.derivative(x + h * k3, u, k4);
  x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// Explicit Euler step (for comparisons in tests).
template <typename Model, typename StateT, typename Input>
void euler_step(const Model& model, StateT& x, const Input& u, Scalar h) noexcept {
  StateT k1;
  model.derivative(x, u, k1);
  x += h * k1;
}

}  // namespace supertwist::sim
