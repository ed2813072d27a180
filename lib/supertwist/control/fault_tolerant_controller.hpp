// One full 200 Hz step of the paper's method: the STO (7)-(8) estimates the thrust loss from
// the measured state and the thrust commanded last step, the STC (10)-(14) computes thrust,
// attitude and body-rate commands that compensate it, and the thrust is normalised for the
// autopilot. This is what the simulator and the PX4 bridge call; it allocates nothing.
//
// Order inside update() at step k:
//   1. observer.update(y_k, f_th,k-1)     -> f̂_loss,k, e_v,k, v1_k
//   2. controller.update(y_k, ref_k, v1_k, compensation_k) -> f_th,k, Phi_d,k, omega_d,k
//   3. T_norm,k = normalize(f_th,k); remember f_th,k for step k+1.
// Fault injection (simulator) or the autopilot sits after step 3: the observer always sees
// the thrust the controller computed, never the reduced one.
#pragma once

#include "supertwist/control/measurement.hpp"
#include "supertwist/control/position_controller.hpp"
#include "supertwist/control/thrust_loss_observer.hpp"
#include "supertwist/control/thrust_normalizer.hpp"
#include "supertwist/control/vehicle_model.hpp"

namespace supertwist::control {

struct FaultTolerantControllerParams {
  VehicleModel model;
  ObserverParams observer;
  PositionControllerParams controller;
  ThrustNormalizerParams normalizer;
};

class FaultTolerantController {
 public:
  explicit FaultTolerantController(const FaultTolerantControllerParams& p = {});

  void reset() noexcept;
  /// After a hover calibration (hover_calibration.hpp): the normaliser takes `hover_thrust`, the
  /// observer is reset (the loss it estimated is now in the normaliser) and the last command's
  /// thrust is restated in the new scale (the newtons its normalised thrust now stands for), which
  /// the observer's next step takes as f_th,k-1. The STC's state is kept (the flight goes on).
  /// False, and nothing changes, when hover_thrust is outside (0, 1). Allocation-free.
  bool recalibrate_hover(Scalar hover_thrust) noexcept;
  /// One step; dt [s] > 0. Returns false (keeping the last command) on non-finite input.
  bool update(const Measurement& y, const TrajectoryPoint& ref, bool compensation,
              Scalar dt) noexcept;
  /// The same step with the observer and the controller on different measurements (state-age
  /// compensation, control/state_predictor.hpp): the observer on y_observer, the sample as it was
  /// taken, with observer_thrust_N the thrust that acted at that instant (in place of f_th,k-1);
  /// the controller on y_control, the state predicted to when the command takes effect.
  /// update(y, ref, c, dt) is update(y, command().f_th_N, y, ref, c, dt).
  bool update(const Measurement& y_observer, Scalar observer_thrust_N, const Measurement& y_control,
              const TrajectoryPoint& ref, bool compensation, Scalar dt) noexcept;

  [[nodiscard]] const Command& command() const noexcept { return cmd_; }
  [[nodiscard]] const ThrustLossObserver& observer() const noexcept { return observer_; }
  [[nodiscard]] const PositionController& controller() const noexcept { return controller_; }
  [[nodiscard]] PositionController& controller() noexcept { return controller_; }
  [[nodiscard]] const ThrustNormalizer& normalizer() const noexcept { return normalizer_; }

 private:
  Command hover_command() const noexcept;

  ThrustLossObserver observer_;
  PositionController controller_;
  ThrustNormalizer normalizer_;
  Command cmd_{};
};

}  // namespace supertwist::control
