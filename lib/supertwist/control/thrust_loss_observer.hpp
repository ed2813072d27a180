// Super-twisting thrust-loss observer (STO) of
//   "A Super-Twisting Observer Design for Thrust-Loss Fault Tolerant Control
//    of Quadrotor Vehicles", eq. (7) and (8), with the body-z dynamics (4).
//
// The observer predicts the body-z velocity
//   dv̂/dt = q v_x^B - p v_y^B - (D_z^B + L_z^B)/M - cos(theta) cos(phi) g + (f_th - f̂_loss)/M   (7)
// and estimates the loss with the super-twisting pair
//   f̂_loss = alpha sig(e_v) + v1,   dv1/dt = beta sign(e_v),   e_v = M (v̂ - v_z^B).         (8)
// By Lemma 3 (and Remark 1) alpha = 1.5 sqrt(f̄1), beta = 1.1 f̄1, where f̄1 bounds |df_loss/dt|
// (the paper's Lemma 3 writes f_1; its proof uses the bound f̄1 of Assumption 1).
//
// Discretisation: explicit Euler at the controller rate, as the paper's 200 Hz
// implementation. One call to update() at step k, with the measurement y_k and
// the thrust f_th,k-1 commanded over the interval that just ended, does exactly:
//   1. (k > 0) propagate the prediction with the right-hand side of (7) frozen at step k-1:
//        v̂_k  = v̂_k-1 + dt * ( a_known,k-1 + (f_th,k-1 - f̂_k-1) / M )
//        v1_k = clamp(v1_k-1 + dt * beta * sign(e_v,k-1), ±v1_limit)
//      (k = 0) initialise v̂_0 = v_z^B,0 so that e_v,0 = 0, and v1_0 = initial_loss_N;
//   2. e_v,k   = M (v̂_k - v_z^B,k);
//   3. f̂_k     = alpha sig(e_v,k) + v1_k;
//   4. store a_known,k = q v_x^B - p v_y^B - (D_z^B + L_z^B)/M - cos(theta) cos(phi) g from y_k.
// The step allocates nothing. A non-finite input or dt makes update() return false and
// leaves state and output untouched.
#pragma once

#include "supertwist/control/vehicle_model.hpp"
#include "supertwist/math/field_table.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

/// Gains of the STO, eq. (8). Defaults are the paper's (Section IV): alpha = 1.30, beta = 0.825,
/// i.e. Remark 1 with f̄1 = 0.75 N/s. The vehicle model (M, g, C_L, C_D) is a VehicleModel.
struct ObserverParams {
  /// alpha [N^(1/2) s^(-1/2)], > 0: f̂ = alpha sig(e_v) with e_v in N s.
  Scalar alpha = 1.30;
  Scalar beta = 0.825;  ///< beta [N/s], > 0.
  /// Guard: |v1| <= v1_limit_ratio * M g. The integrator of (8b) cannot grow without bound
  /// while e_v is stuck (e.g. when the vehicle sits on the ground); a loss larger than the
  /// hover weight is not recoverable anyway. > 0.
  Scalar v1_limit_ratio = 1.0;
  Scalar initial_loss_N = 0.0;  ///< v1 at the first step [N], finite.

  /// Remark 1 applied to (8): alpha = 1.5 sqrt(f̄1), beta = 1.1 f̄1 for a fault-rate bound f̄1 [N/s].
  static ObserverParams from_fault_rate_bound(Scalar f1_bar_N_per_s);

  /// The table; throws fields::FieldError ("observer.beta: -1 is out of range (allowed ...)").
  void validate() const;

  static constexpr const char* kSection = "observer";
  /// f̄1 [N/s]: a reader may take it instead of alpha and beta (from_fault_rate_bound); not stored.
  static constexpr fields::Field kFaultRateBound{"f1_bar", "N/s", fields::Range::positive(1e6)};
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"alpha", "N^(1/2)/s", Range::positive(1e6)}, p.alpha);
    v(Field{"beta", "N/s", Range::positive(1e6)}, p.beta);
    v(Field{"v1_limit_ratio", "", Range::positive(100.0)}, p.v1_limit_ratio);
    v(Field{"initial_loss", "N", Range::closed(-1e4, 1e4)}, p.initial_loss_N);
  }
};

/// What the observer needs at each step, all measured (never the true fault).
struct ObserverInput {
  Vec3 v_W = Vec3::Zero();      ///< Inertial velocity [m/s] (z up).
  Vec3 euler = Vec3::Zero();    ///< Attitude Phi = [phi, theta, psi] [rad].
  Vec3 omega_B = Vec3::Zero();  ///< Body rates [p, q, r] [rad/s].
  Scalar f_th_N = 0.0;          ///< Thrust commanded over the step that just ended [N] (pre-fault).
};

struct ObserverOutput {
  Scalar f_loss_hat_N = 0.0;  ///< f̂_loss [N] of (8a).
  Scalar e_v_Ns = 0.0;        ///< e_v = M (v̂ - v_z^B) [N s = kg m/s].
  Scalar v1_N = 0.0;          ///< Integral part v1 of (8) [N]; equals f̂_loss - alpha sig(e_v).
  Scalar v_hat_z = 0.0;       ///< Predicted body-z velocity v̂ [m/s].
};

class ThrustLossObserver {
 public:
  explicit ThrustLossObserver(const VehicleModel& model = {}, const ObserverParams& params = {});

  /// Forgets the state; the next update() re-initialises from its measurement.
  void reset() noexcept;

  /// One explicit-Euler step of (7)-(8), in the order documented above. dt [s] > 0.
  /// Returns false (and changes nothing) on non-finite input or a bad dt.
  bool update(const ObserverInput& in, Scalar dt) noexcept;
  /// The same, with the sines and cosines of in.euler already computed (shared with the
  /// controller inside one step); `trig` must be EulerTrig(in.euler).
  bool update(const ObserverInput& in, const math::EulerTrig& trig, Scalar dt) noexcept;

  [[nodiscard]] const ObserverOutput& output() const noexcept { return out_; }
  [[nodiscard]] const ObserverParams& params() const noexcept { return params_; }
  [[nodiscard]] const VehicleModel& model() const noexcept { return model_; }
  [[nodiscard]] bool initialized() const noexcept { return initialized_; }

  /// The body-z "known" acceleration of (4)/(7) without the thrust terms [m/s^2]:
  /// q v_x^B - p v_y^B - (D_z^B + L_z^B)/M - cos(theta) cos(phi) g.
  [[nodiscard]] static Scalar known_acceleration_z(const VehicleModel& m, const ObserverInput& in,
                                                   const math::EulerTrig& trig,
                                                   Scalar* v_z_B = nullptr) noexcept;

 private:
  VehicleModel model_;
  ObserverParams params_;
  ObserverOutput out_{};
  bool initialized_ = false;
  Scalar v_hat_ = 0.0;    // v̂_k
  Scalar v1_ = 0.0;       // v1_k
  Scalar a_known_ = 0.0;  // a_known,k (for the next propagation)
  Scalar v1_limit_ = 0.0;
};

}  // namespace supertwist::control
