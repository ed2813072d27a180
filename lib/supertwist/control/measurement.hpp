// The step's input and output, shared by the paper's controller, the baselines, the reference
// trajectories and everything that flies them (simulator closed loop, PX4 bridge):
//   TrajectoryPoint  the reference at one instant: x_d, v_d, a_d and psi_d of (10)-(14);
//   Measurement      the measured state a vehicle (or the simulator's sensors) provides;
//   Command          what the outer controller commands (thrust, attitude, body rates) and what it
//                    estimated on the way (observer output).
#pragma once

#include "supertwist/math/types.hpp"

namespace supertwist::control {

struct TrajectoryPoint {
  Vec3 position = Vec3::Zero();      ///< x_d [m]
  Vec3 velocity = Vec3::Zero();      ///< v_d [m/s]
  Vec3 acceleration = Vec3::Zero();  ///< a_d [m/s^2]
  Scalar yaw = 0.0;                  ///< psi_d [rad]
};

/// The measured state a vehicle (or the simulator's sensors) provides.
struct Measurement {
  Vec3 x_W = Vec3::Zero();      ///< Position [m], inertial z up.
  Vec3 v_W = Vec3::Zero();      ///< Velocity [m/s].
  Vec3 euler = Vec3::Zero();    ///< Phi = [phi, theta, psi] [rad].
  Vec3 omega_B = Vec3::Zero();  ///< Body rates [rad/s].
  /// How old x_W, v_W, euler are at this step [s] (>= 0; 0 when unknown).
  Scalar age_s = 0.0;
  /// False when x_W, v_W, euler are a sample already handed over at an earlier step (held).
  bool fresh = true;
};

struct Command {
  Scalar f_th_N = 0.0;            ///< Thrust the controller computed (13a) [N], before any fault.
  Scalar thrust_norm = 0.0;       ///< Normalised collective thrust [0, 1] for the autopilot.
  Vec3 euler_d = Vec3::Zero();    ///< Phi_d [rad].
  Vec3 omega_d_B = Vec3::Zero();  ///< omega_d of (14) [rad/s].
  Scalar f_loss_hat_N = 0.0;      ///< f̂_loss [N].
  Scalar e_v_Ns = 0.0;            ///< e_v = M (v̂ - v_z^B) [N s].
  /// Δk̂ = f̂_loss / f_th, the paper's estimate of the effectiveness loss at one instant: this
  /// step's f̂_loss over this step's f_th (0 when |f_th| < 1e-6 N).
  Scalar dk_hat = 0.0;
  bool compensation = true;  ///< Whether (13a) included the compensation terms.
};

}  // namespace supertwist::control
