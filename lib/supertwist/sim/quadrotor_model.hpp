// Rigid-body quadrotor of the paper, eq. (1a)-(1d), with four first-order motors: the physics only,
// xdot = f(x, u), kept apart from the integrator (rk4.hpp), agilib style.
//
//   (1a)  dx/dt     = v
//   (1b)  dv/dt     = (R [0, 0, sum_i e_i F_i]^T - L - D - M g) / M,  L = C_L [0, 0, |v_a|^2]^T,
//                     D = C_D |v_a| v_a, g = [0, 0, g]^T (inertial frame, z up), with v_a = v - w
//                     the velocity relative to the air (w: the wind, wind.hpp; zero by default).
//                     Lift law (VehicleParams::lift): the paper's |v_a|^2 by default; `horizontal`
//                     takes only the horizontal part, v_a,x^2 + v_a,y^2 (Remark 5: the lift of
//                     horizontal flight), so that a vertical fall is not pushed down ever faster.
//   (1c)  attitude as a unit quaternion q_WB (body FLU -> inertial): dq/dt = 1/2 q ⊗ [0, omega_B];
//         Euler angles per (2a) are derived from it (math::euler_from_quaternion), never
//         integrated, so the representation has no singularity.
//   (1d)  domega_B/dt = J^-1 (tau_B - omega_B x J omega_B)
//   motor dF_i/dt   = (F_cmd,i - F_i) / tau_m                      (first-order thrust lag)
// e_i in [0, 1] is the effectiveness of motor i (per-motor fault: motor i delivers e_i F_i).
//
// One simulator step (QuadrotorModel::step) integrates this system over h with the inputs held:
// the motor lag, linear with a held command, exactly, F_i(t + s) = F_cmd,i + (F_i - F_cmd,i)
// e^(-s/tau_m); the rigid body, (1a)-(1d), by classic RK4 with the motor thrusts taken at each
// stage's instant from that solution (t, t + h/2, t + h). It is RK4 of the same ODE with the
// motor states solved in closed form rather than approximated by RK4's fourth-order Taylor
// polynomial of the exponential; the two differ by (h/tau_m)^5/120 of the motor's step per step
// (8.5e-10 at 1 kHz and tau_m = 25 ms). derivative() is the whole right-hand side, for any
// integrator (rk4.hpp).
//
// X frame, PX4 "quad X" numbering, in body FLU with a = arm / sqrt(2):
//   motor 1 front-right (+a, -a), CCW;  motor 2 rear-left (-a, +a), CCW;
//   motor 3 front-left (+a, +a), CW;    motor 4 rear-right (-a, -a), CW.
// tau_x = sum y_i e_i F_i, tau_y = -sum x_i e_i F_i, tau_z = sum s_i c e_i F_i with s_i = -1 for
// the CCW rotors (their reaction torque turns the body clockwise seen from above) and +1 for CW.
#pragma once

#include "supertwist/math/types.hpp"
#include "supertwist/sim/vehicle_params.hpp"

namespace supertwist::sim {

/// Named indices into the state vector (segments of length 3, 4, 3, 4).
enum StateIndex : int {
  kPos = 0,     ///< x_W [m], 3
  kVel = 3,     ///< v_W [m/s], 3
  kQuat = 6,    ///< q_WB as (w, x, y, z), 4
  kOmega = 10,  ///< omega_B = [p, q, r] [rad/s], 3
  kMotor = 13,  ///< F_1..F_4 motor thrust states [N], 4
  kStateSize = 17,
};

using State = Vector<kStateSize>;

/// Inputs held over one physics step.
struct PlantInput {
  Vec4 motor_thrust_cmd_N = Vec4::Zero();   ///< F_cmd,i [N], in [0, F_max].
  Vec4 motor_effectiveness = Vec4::Ones();  ///< e_i = 1 - Δk_i in [0, 1].
  Vec3 wind_W = Vec3::Zero();               ///< Wind [m/s], inertial frame (wind.hpp).
};

/// Builds a state from its parts (the quaternion from Euler angles per (2a)).
State make_state(const Vec3& x_W, const Vec3& v_W, const Vec3& euler, const Vec3& omega_B,
                 const Vec4& motor_thrust_N) noexcept;

class QuadrotorModel {
 public:
  explicit QuadrotorModel(const VehicleParams& p = {});

  /// xdot = f(x, u) of (1a)-(1d) and the motor lag. Accepts a non-unit quaternion (RK4 stages):
  /// the rotation used is that of q/|q|. Allocation-free.
  void derivative(const State& x, const PlantInput& u, State& xdot) const noexcept;

  /// What step() needs for a step length h, computed once (the exponentials of the motor lag):
  /// for this model only (they hold its tau_m).
  struct StepCoefficients {
    Scalar h = 0.0;         ///< [s], > 0
    Scalar lag_half = 0.0;  ///< e^(-h / (2 tau_m))
    Scalar lag_full = 0.0;  ///< e^(-h / tau_m)
  };
  [[nodiscard]] StepCoefficients step_coefficients(Scalar h) const noexcept;

  /// One step t -> t + h with u held (see the top of this file), the quaternion renormalised at
  /// its end. Allocation-free.
  void step(State& x, const PlantInput& u, const StepCoefficients& c) const noexcept;

  /// The constants step() works with, for stepping several vehicles in lock-step
  /// (plant_batch.hpp, which repeats step()'s arithmetic operation for operation).
  struct StepConstants {
    Scalar arm_a = 0.0;               ///< arm / sqrt(2) [m]
    Scalar yaw_moment = 0.0;          ///< c [m]
    Scalar inv_mass = 0.0;            ///< 1/M [1/kg]
    Scalar c_drag = 0.0;              ///< C_D
    Scalar c_lift = 0.0;              ///< C_L
    Scalar gravity = 0.0;             ///< g [m/s^2]
    Vec3 inertia = Vec3::Zero();      ///< diag J [kg m^2]
    Vec3 inv_inertia = Vec3::Zero();  ///< diag J^-1
    bool horizontal_lift = false;     ///< LiftLaw::kHorizontal
    bool diagonal_inertia = false;    ///< Only then are the diagonals the whole of J and J^-1
  };
  [[nodiscard]] StepConstants step_constants() const noexcept;

  /// Renormalises the quaternion (called after each integration step).
  static void normalize(State& x) noexcept;

  /// Body-frame torque [N m] and total thrust [N] of the delivered motor thrusts e_i F_i.
  void wrench(const Vec4& F, Vec3& torque_B, Scalar& thrust_N) const noexcept {
    // Summed in pairs, as Eigen's F.sum() does with SIMD, written out so that the order does not
    // depend on the target (plant_batch.cpp repeats it).
    thrust_N = (F(0) + F(2)) + (F(1) + F(3));
    torque_B.x() = a_ * (-F(0) + F(1) + F(2) - F(3));
    torque_B.y() = -a_ * (F(0) - F(1) + F(2) - F(3));
    torque_B.z() = p_.yaw_moment_coefficient_m * (-F(0) - F(1) + F(2) + F(3));
  }

  [[nodiscard]] const VehicleParams& params() const noexcept { return p_; }
  /// Motor position x_i, y_i [m] and yaw sign s_i (see the table above), i in 0..3.
  [[nodiscard]] static Vec4 motor_x_sign() noexcept { return {1.0, -1.0, 1.0, -1.0}; }
  [[nodiscard]] static Vec4 motor_y_sign() noexcept { return {-1.0, 1.0, 1.0, -1.0}; }
  [[nodiscard]] static Vec4 motor_yaw_sign() noexcept { return {-1.0, -1.0, 1.0, 1.0}; }

 private:
  static constexpr int kRigidSize = kMotor;  // position, velocity, quaternion, body rates
  using RigidState = Vector<kRigidSize>;
  struct StageWrench {  // thrust and body torque of the delivered motor thrusts at one instant
    Scalar thrust_N;
    Vec3 torque_B;
  };
  /// (1a)-(1d) for the rigid-body part of x (its first kRigidSize entries) under wrench w.
  template <typename Derived>
  void rigid_derivative(const Eigen::MatrixBase<Derived>& x, const StageWrench& w,
                        const Vec3& wind_W, RigidState& xdot) const noexcept;
  /// J^-1 (tau - omega x J omega), with the diagonal inertia of every shipped vehicle in 6 flops.
  [[nodiscard]] Vec3 angular_acceleration(const Vec3& torque_B, const Vec3& w) const noexcept;

  VehicleParams p_;
  Mat3 J_;
  Mat3 J_inv_;
  bool diagonal_inertia_;  // J (and so J^-1) has exact zeros off the diagonal
  Scalar a_;               // arm / sqrt(2) [m]
  Scalar inv_mass_;        // 1/M
  Scalar inv_tau_;         // 1/tau_m
  bool horizontal_lift_;
};

}  // namespace supertwist::sim
