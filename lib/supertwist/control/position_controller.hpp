// Super-twisting position controller (STC) of the paper, eq. (10)-(14):
//   sliding surfaces   sigma_i = (v_i - v_d,i) + lambda_i (x_i - x_d,i)                     (10)
//   super-twisting     u_i = -k1_i sig(sigma_i) + w_i + f_i,   dw_i/dt = -k2_i sign(sigma_i)  (11)
//   feed-forward       f_x,y = a_d + D/M - lambda (v - v_d),
//                      f_z = a_d,z + T_z/M - lambda_z (v_z - v_d,z),  T_z = D_z + L_z + M g   (12)
//   thrust             f_th = M f_nom + [f̂_loss - alpha sig(e_v)]   (bracket: compensation)  (13a)
//                           = M f_nom + [v1]                          (the observer's v1, (8))
//                      f_nom = |u|                                                          (13b)
//   attitude           theta_d = atan((c_psi u_x + s_psi u_y) / u_z)                         (13c)
//                      phi_d   = asin((s_psi u_x - c_psi u_y) / f_nom)                        (13d)
//   body rates         omega_d = -lambda_omega R_q(Phi) (Phi - Phi_d)                          (14)
// Gains by Remark 1: k1 = 1.5 sqrt(d1), k2 = 1.1 d1 (paper: d1 = 0.1 for x, y and 0.05 for z).
//
// Note on (13a): by (8a) f̂_loss = alpha sig(e_v) + v1, so the bracket f̂_loss - alpha sig(e_v) is
// exactly the observer's integrator v1 -- the controller takes v1 itself (ControllerInput::v1_N),
// so it cannot disagree with the observer about alpha. Why the paper subtracts alpha sig(e_v)
// (Remark 3): with it the disturbance left to the controller is mu = f_loss - v1 (Lemma 3), whose
// derivative is bounded, |dmu/dt| <= beta + f̄1, so Lemma 1 applies to the closed loop (17);
// compensating with f̂_loss itself would leave a disturbance involving alpha sig(e_v), whose
// derivative is not bounded (sig is not C^1 at e_v = 0). The command itself is only continuous.
// With the observer's design adaptive the estimate has no alpha sig(e_v) term (it is v1, or the
// refinement's loss, whose rate is bounded), and that estimate is compensated:
// ThrustLossObserver::output().compensated_N gives the right one for either design.
//
// Discretisation (explicit Euler): update() at step k computes sigma_k, u_k with w_k and the
// command from them, then advances w_k+1 = w_k - dt k2 sign(sigma_k) (subject to anti-windup).
//
// Guards (each also commented where it acts):
//   * u_z >= min_vertical_accel: a quadrotor cannot push downwards; this keeps (13c) from dividing
//     by zero or flipping the attitude, and keeps f_nom > 0 for (13d).
//   * tilt limit: |u_xy| <= tan(max_tilt) u_z, by scaling u_xy (the vertical channel has priority).
//   * the asin argument of (13d) is clamped to [-1, 1] against rounding.
//   * f_th is clamped to [thrust_min_N, thrust_max_N]; while a limit (thrust, tilt, u_z) is active
//     the integrator that pushes further into it is frozen, and |w_i| <= w_limit always.
//   * omega_d is clamped to max_body_rate per axis; the yaw error of (14) is wrapped to [-pi, pi).
//   * non-finite input or dt: update() returns false and keeps the last command (initially hover).
#pragma once

#include "supertwist/control/measurement.hpp"
#include "supertwist/control/vehicle_model.hpp"
#include "supertwist/math/field_table.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

/// k1, k2 of (11) by Remark 1: k1 = 1.5 sqrt(d1), k2 = 1.1 d1, for a disturbance-rate bound d1.
struct SuperTwistingGains {
  Scalar k1 = 0.0;
  Scalar k2 = 0.0;
  static SuperTwistingGains from_d1(Scalar d1);
};

struct PositionControllerParams {
  Vec3 lambda{4.0, 4.0, 4.0};  ///< lambda_x,y,z of (10) [1/s], > 0.
  Scalar lambda_omega = 1.0;   ///< lambda_omega of (14) [1/s], > 0.
  /// k1 of (11) per axis [m^(1/2)/s^(3/2)], > 0. Default: Remark 1, d1 = [0.1, 0.1, 0.05].
  Vec3 k1{1.5 * 0.31622776601683794, 1.5 * 0.31622776601683794, 1.5 * 0.22360679774997896};
  /// k2 of (11) per axis [m/s^3], > 0. Default: Remark 1, d1 = [0.1, 0.1, 0.05].
  Vec3 k2{1.1 * 0.1, 1.1 * 0.1, 1.1 * 0.05};
  Scalar max_tilt_rad =
      45.0 * kPi / 180.0;           ///< Tilt limit (PX4 MPC_TILTMAX_AIR default) (0, pi/2).
  Scalar min_vertical_accel = 1.0;  ///< Lower bound of u_z [m/s^2], (0, g).
  Scalar thrust_min_N = 0.5;        ///< Lower limit of f_th [N], >= 0.
  Scalar thrust_max_N = 25.0;       ///< Upper limit of f_th [N], > thrust_min_N.
  Scalar w_limit = 5.0;             ///< Bound on |w_i| of (11b) [m/s^2], > 0.
  Scalar max_body_rate = 220.0 * kPi / 180.0;  ///< |omega_d,i| limit [rad/s] (PX4 MC_ROLLRATE_MAX).

  /// Sets k1, k2 from d1 per axis by Remark 1.
  void set_gains_from_d1(const Vec3& d1);
  /// The table, plus thrust_max > thrust_min. Throws fields::FieldError ("stc.max_tilt_deg").
  void validate() const;

  static constexpr const char* kSection = "stc";
  /// d1 per axis [m/s^3]: a reader may take it instead of k1 and k2 (set_gains_from_d1); not
  /// stored.
  static constexpr fields::Field kDisturbanceRateBound{"d1", "m/s^3", fields::Range::positive(1e6)};
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range, fields::kDegree;
    v(Field{"lambda", "1/s", Range::positive(1e4)}, p.lambda);
    v(Field{"lambda_omega", "1/s", Range::positive(1e4)}, p.lambda_omega);
    v(Field{"k1", "m^(1/2)/s^(3/2)", Range::positive(1e6)}, p.k1);
    v(Field{"k2", "m/s^3", Range::positive(1e6)}, p.k2);
    v(Field{"max_tilt_deg", "deg", Range::positive(89.9), kDegree}, p.max_tilt_rad);
    v(Field{"min_vertical_accel", "m/s^2", Range::positive(100.0)}, p.min_vertical_accel);
    v(Field{"thrust_min", "N", Range::non_negative(1e5)}, p.thrust_min_N);
    v(Field{"thrust_max", "N", Range::positive(1e5)}, p.thrust_max_N);
    v(Field{"w_limit", "m/s^2", Range::positive(1e4)}, p.w_limit);
    v(Field{"max_body_rate_deg", "deg/s", Range::positive(1e5), kDegree}, p.max_body_rate);
  }
};

struct ControllerInput {
  Vec3 x_W = Vec3::Zero();    ///< Measured position [m] (inertial, z up).
  Vec3 v_W = Vec3::Zero();    ///< Measured velocity [m/s].
  Vec3 euler = Vec3::Zero();  ///< Measured attitude Phi [rad].
  TrajectoryPoint reference;  ///< x_d, v_d, a_d, psi_d.
  /// The compensation of (13a) [N]: the observer's integral part v1 of (8), = f̂_loss - alpha
  /// sig(e_v) (design paper), or its estimate (adaptive):
  /// ThrustLossObserver::output().compensated_N.
  Scalar v1_N = 0.0;
  bool compensation = true;  ///< Adds v1 to (13a) when true.
};

struct ControllerOutput {
  Scalar f_th_N = 0.0;            ///< Commanded thrust (13a) after limits [N].
  Scalar f_nom = 0.0;             ///< f_nom = |u| of (13b) [m/s^2].
  Vec3 u_W = Vec3::Zero();        ///< u_nom of (11a) after the u_z and tilt guards [m/s^2].
  Vec3 euler_d = Vec3::Zero();    ///< Phi_d [rad] of (13c), (13d) and psi_d.
  Vec3 omega_d_B = Vec3::Zero();  ///< omega_d [rad/s] of (14), after the rate limit.
  Vec3 sigma = Vec3::Zero();      ///< Sliding variables (10) [m/s].
  Vec3 w = Vec3::Zero();          ///< Super-twisting integrators w_i used in this step [m/s^2].
  bool thrust_limited = false;    ///< f_th hit thrust_min_N or thrust_max_N.
  bool tilt_limited = false;      ///< |u_xy| was scaled down to the tilt limit.
  bool vertical_limited = false;  ///< u_z was raised to min_vertical_accel.
};

class PositionController {
 public:
  explicit PositionController(const VehicleModel& model = {},
                              const PositionControllerParams& p = {});

  /// Zeroes the integrators w and restores the hover command.
  void reset() noexcept;
  /// One step of (10)-(14); dt [s] > 0. Returns false and keeps the last command on bad input.
  bool update(const ControllerInput& in, Scalar dt) noexcept;
  /// The same, with the sines and cosines of in.euler already computed; `trig` must be
  /// EulerTrig(in.euler).
  bool update(const ControllerInput& in, const math::EulerTrig& trig, Scalar dt) noexcept;
  /// Zeroes the altitude integrator w_z alone: what it had built up against a constant thrust
  /// loss is forgotten once that loss is in the thrust normaliser (a hover calibration).
  void reset_vertical_integrator() noexcept { w_.z() = 0.0; }
  /// Stops the integrators from changing (e.g. while the pilot has control); commands still update.
  void set_integrators_frozen(bool frozen) noexcept { frozen_ = frozen; }

  [[nodiscard]] const ControllerOutput& output() const noexcept { return out_; }
  [[nodiscard]] const Vec3& integrators() const noexcept { return w_; }
  [[nodiscard]] const PositionControllerParams& params() const noexcept { return p_; }
  [[nodiscard]] const VehicleModel& model() const noexcept { return model_; }
  /// The command held before the first update and after reset(): f_th = M g, level, no rates.
  [[nodiscard]] ControllerOutput hover_command() const noexcept;

 private:
  VehicleModel model_;
  PositionControllerParams p_;
  ControllerOutput out_{};
  Vec3 w_ = Vec3::Zero();
  bool frozen_ = false;
  Scalar tan_max_tilt_ = 1.0;
  Scalar yaw_cache_ = 0.0, cos_yaw_ = 1.0, sin_yaw_ = 0.0;  // sin/cos of the last psi_d
};

}  // namespace supertwist::control
