// One full 200 Hz step of the paper's method: the STO (7)-(8) estimates the thrust loss from
// the measured state and the thrust commanded last step, the STC (10)-(14) computes thrust,
// attitude and body-rate commands that compensate it, and the thrust is normalised for the
// autopilot. This is what the simulator and the PX4 bridge call; it allocates nothing.
//
// Order inside update() at step k:
//   1. observer.update(y_k, f_th,k-1)     -> f̂_loss,k, e_v,k
//   2. controller.update(y_k, ref_k, f̂_loss,k, e_v,k, compensation_k) -> f_th,k, Phi_d,k, omega_d,k
//   3. T_norm,k = normalize(f_th,k); remember f_th,k for step k+1.
// Fault injection (simulator) or the autopilot sits after step 3: the observer always sees
// the thrust the controller computed, never the reduced one.
#pragma once

#include "supertwist/control/position_controller.hpp"
#include "supertwist/control/thrust_loss_observer.hpp"
#include "supertwist/control/thrust_normalizer.hpp"
#include "supertwist/control/trajectory.hpp"
#include "supertwist/control/vehicle_model.hpp"

namespace supertwist::control {

struct FaultTolerantControllerParams {
  VehicleModel model;
  ObserverParams observer;
  PositionControllerParams controller;  ///< controller.observer_alpha is set from observer.alpha.
  ThrustNormalizerParams normalizer;
};

/// The measured state a vehicle (or the simulator's sensors) provides.
struct Measurement {
  Vec3 x_W = Vec3::Zero();      ///< Position [m], inertial z up.
  Vec3 v_W = Vec3::Zero();      ///< Velocity [m/s].
  Vec3 euler = Vec3::Zero();    ///< Phi = [phi, theta, psi] [rad].
  Vec3 omega_B = Vec3::Zero();  ///< Body rates [rad/s].
};

struct Command {
  Scalar f_th_N = 0.0;           ///< Thrust the controller computed (13a) [N], before any fault.
  Scalar thrust_norm = 0.0;      ///< Normalised collective thrust [0, 1] for the autopilot.
  Vec3 euler_d = Vec3::Zero();   ///< Phi_d [rad].
  Vec3 omega_d_B = Vec3::Zero(); ///< omega_d of (14) [rad/s].
  Scalar f_loss_hat_N = 0.0;     ///< f̂_loss [N].
  Scalar e_v_N = 0.0;            ///< e_v [N].
  Scalar dk_hat = 0.0;           ///< f̂_loss / f_th (this step's f_th), 0 when f_th ~ 0.
  bool compensation = true;      ///< Whether (13a) included the compensation terms.
};

class FaultTolerantController {
 public:
  explicit FaultTolerantController(const FaultTolerantControllerParams& p = {});

  void reset() noexcept;
  /// One step; dt [s] > 0. Returns false (keeping the last command) on non-finite input.
  bool update(const Measurement& y, const TrajectoryPoint& ref, bool compensation, Scalar dt) noexcept;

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
