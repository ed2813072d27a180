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
//
// ---- design: adaptive (opt-in; ObserverParams::design) ------------------------------------
// The same sliding variable and the same model (7), with five changes, each switchable so that
// its effect can be measured alone (AdaptiveObserverParams):
//
//  A. The thrust the vehicle really makes (motor_lag). The motors follow the command through a
//     first-order lag of time constant tau (the vehicle's motor time constant), so over a step of
//     length h with f_th held the modelled thrust f_act moves exactly as
//        f_act(t_k + h) = f_th + (f_act(t_k) - f_th) exp(-h/tau),
//     and (7) integrates its exact integral over the step,
//        I_k = h f_th + (f_act(t_k) - f_th) tau (1 - exp(-h/tau)),
//     instead of h f_th (the paper's: the lag then shows up as a loss, 3-4 % of it in the paper's
//     flights).
//  B. The prediction of the instant the measurement was taken (latency_aligned). A sample that is
//     `age` seconds old (mocap latency plus the time it has been held) is compared with the
//     prediction of t_k - age, interpolated in a ring of the last kHistory predictions; the
//     correction is a shift of the whole predicted trajectory (the prediction's right-hand side
//     does not depend on v̂, so shifting the past by a constant shifts the present by the same
//     constant). A held sample (Measurement::fresh false) is not used twice: the step only
//     predicts, and the next fresh sample corrects over the whole time since the last one.
//  C. Implicit Euler of the super-twisting pair (implicit), after Acary & Brogliato (2010) and
//     Brogliato, Polyakov & Efimov (IEEE TAC 2020). With the uncorrected prediction v̂⁻ (of (7)
//     with v1 of the last correction, over the time h since it) and the innovation
//     p = M (v̂⁻(t_k - age) - v_z^B), the corrected e = M (v̂(t_k - age) - v_z^B) and v1 solve
//        e = p - h alpha sig(e) - h^2 beta s,   v1 <- v1 + h beta s,   s in Sign(e),
//     whose unique solution is in closed form:
//        |p| <= h^2 beta:  e = 0, s = p / (h^2 beta)      (on the sliding set: v1 takes up exactly
//                                                           the innovation; no chattering);
//        otherwise:        s = sign(p), sqrt|e| = (-h alpha + sqrt(h^2 alpha^2 + 4(|p| - h^2
//        beta)))/2.
//     The discrete sliding set is reached in finite time and kept without the O(h) chattering of
//     explicit Euler (Brogliato et al. 2020, Thm. 1; Koch & Reichhartinger 2019 for the discrete-
//     time super-twisting family). With implicit off, an explicit step at the innovation itself:
//     e = p, v1 <- v1 + h beta sign(p), v̂ shifted by -h alpha sig(p)/M.
//  D. Adaptive gains for an unknown f̄1 (adaptive_gains), Remark 2's suggestion, in the form of
//     Shtessel, Taleb & Plestan (Automatica 2012): the gains follow a bound L (N/s),
//     alpha = alpha_factor sqrt(L), beta = 1.1 L (Remark 1 with alpha_factor 1.5), and at each
//     correction over h, with ē the first-order filter (band_filter) of e:
//        e changes sign:  L <- gain_min + gain_drop (L - gain_min)        (v1 has caught up)
//        |ē| >  band:     L <- min(L + h gain_rise, gain_max)              (away from sliding)
//        |ē| <= band:     L <- gain_min + (L - gain_min) exp(-h gain_decay) (back to quiet)
//     band is set above the sensor noise of ē (e = M (v̂ - v_z^B) has 8 mN s of noise for 0.8 kg
//     and 1 cm/s; the 20 ms filter takes a third of it off), so noise alone does not raise the
//     gains, while a loss makes e grow steadily (by the missing force per second) and does.
//     While L grows faster than the loss can change, the Lyapunov argument of Shtessel et al.
//     (their Thm. 1, with beta/alpha^2 constant as here) brings e into the band in finite time;
//     inside it the gains shrink, and they grow again as soon as e leaves it: e stays in a band
//     of the order of `band` (a real, not an ideal, sliding mode). The drop at a sign change
//     limits the overshoot of v1 that large gains would carry past the loss. With adaptive_gains
//     off, alpha and beta are the fixed gains of ObserverParams.
//  E. A least-squares refinement of the estimate (refine). The pair's v1 moves by at most
//     h beta sign(e) per correction: after the gains of D have caught a change, the last 5-10 %
//     of it are closed at the resting gain, slowly, because the sign of a noisy innovation says
//     little about a small bias (with 1 cm/s of noise a 0.05 N residual takes about 0.5 s). The
//     information is there: a least-squares fit of the loss to the same innovations is within
//     3 % of a 0.8 N step 0.2 s after it. So the estimate is the Kalman filter of
//        x = [d, f, r]:  d' = v1 - f - r t  (d = M (v̂_E - v̂): its prediction against (7)'s),
//                        f' = r + w_f,  r' = w_r   (E[w_f^2] = q_f, E[w_r^2] = q_r),
//     measured through the same aligned innovation: M v_z^B = M v̂(t_k - age) + d + n,
//     E[n^2] = (M refine_velocity_noise)^2, i.e. an innovation of -(p + d). Between changes its
//     gains are the steady ones of q_f, q_r (the loss as a slow random walk with a rate, so a
//     ramp is followed without lag). When D declares a change (L above refine_trigger) the loss's
//     variance is re-opened once, P += refine_reopen g g^T with g = [-refine_lead, 1, 0]: a jump
//     of the loss that began refine_lead seconds before it was detected, so the innovation built
//     up since then is explained by the loss and not by the velocity. After that the gains fall
//     as least squares' do (as 1/t) back to the steady ones: fast right after a change, quiet
//     later. The pair (C, D) keeps running unchanged: it is the detector, and its v1 is reported
//     (ObserverOutput::v1_N). With refine off, the estimate is v1.
//     Convergence: the filter's error is that of a linear, stable (observable [d, f, r] from d)
//     estimator; after a change its mean follows least squares, so for a constant loss it falls
//     as the information grows (as 1/t^(3/2) in time for white velocity noise) whatever the
//     size of the change. The pair's finite-time argument (D) is untouched.
//
// The estimate (adaptive): f̂_loss = the refinement's f (E), or v1 with refine off: the integral
// part, without the paper's alpha sig(e) (on the sliding set e = 0 and the paper's f̂ = alpha
// sig(e) + v1 equals v1; off it, alpha sig(e) is mostly the measurement's noise: 1 cm/s turns
// into 0.12 N through alpha = 1.3). (13a) compensates f̂_loss (ObserverOutput::compensated_N);
// the paper's design compensates v1.
//
// Order of one adaptive update() at step k (h = dt):
//   1. propagate: v̂ += h a_known,k-1 + (I_k - h v1)/M   (I_k of A, or h f_th,k-1), f_act moves;
//      push v̂ into the ring; h_c += h (time since the last correction);
//      E predicts x and P over the step (with v1 of the last correction);
//   2. if the sample is fresh: p against v̂(t_k - age) (B; age 0 when not aligned), then the
//      implicit (C) or explicit step over h_c, v̂ shifted by (e - p)/M, v1 clamped to ±v1_limit,
//      L updated (D); E re-opens on a change (L of this correction), corrects with -(p + d),
//      then d -= e - p (the shift of v̂); h_c = 0;
//   3. output f̂ = f of E (or v1), e_v = e (of the last correction), v̂ = v̂_k;
//   4. store a_known,k from y_k.
#pragma once

#include <array>

#include "supertwist/control/vehicle_model.hpp"
#include "supertwist/math/field_table.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

/// The observer's design: the paper's (7)-(8) as published, or the adaptive design above.
enum class ObserverDesign { kPaper, kAdaptive };
/// "paper", "adaptive".
const char* observer_design_name(ObserverDesign d) noexcept;

/// Parameters of design: adaptive (the top of this file); each part can be switched off alone.
struct AdaptiveObserverParams {
  bool adaptive_gains = true;  ///< D: gains that follow the bound L (else alpha, beta fixed).
  /// L at rest [N/s] (alpha = 1.5 sqrt(L), beta = 1.1 L): low, so that the steady state is quiet.
  Scalar gain_min = 0.3;
  Scalar gain_max = 80.0;    ///< Upper bound of L [N/s], >= gain_min.
  Scalar gain_rise = 400.0;  ///< dL/dt while |e| > band [(N/s)/s].
  Scalar gain_decay = 10.0;  ///< Rate of the return of L to gain_min while |e| <= band [1/s].
  /// alpha = alpha_factor sqrt(L), beta = 1.1 L: Remark 1 is alpha_factor 1.5, the least that
  /// converges; more damps the transient (less overshoot of v1 after an abrupt loss) [-].
  Scalar alpha_factor = 1.5;
  /// The part of L - gain_min kept when e changes sign (v1 has caught up with the loss) [-].
  Scalar gain_drop = 0.7;
  /// |ē| above which L grows [N s]: above the noise of e = M (v̂ - v_z^B) (ē: below).
  Scalar band = 0.015;
  /// Time constant of the first-order filter ē of e that the adaptation watches [s] (0: e
  /// itself). Averages the sensor noise out of the decision to raise the gains.
  Scalar band_filter_s = 0.02;
  bool implicit = true;   ///< C: implicit Euler of the pair (else explicit, as the paper).
  bool motor_lag = true;  ///< A: integrate the thrust through the motor lag.
  Scalar motor_time_constant_s = 0.025;  ///< tau of A [s] (the vehicle's motors).
  bool latency_aligned = true;  ///< B: compare with the prediction of the sample's instant.
  /// E: the estimate is the least-squares refinement of the loss and its rate from the same
  /// innovations, re-opened when L shows a change (else the estimate is v1).
  bool refine = true;
  /// Standard deviation of the measured vertical velocity the refinement weighs by [m/s] (the
  /// vehicle's velocity noise).
  Scalar refine_velocity_noise = 0.01;
  Scalar refine_loss_noise = 0.01;   ///< q_f: random walk of the loss between changes [N^2/s].
  Scalar refine_rate_noise = 0.001;  ///< q_r: random walk of its rate [N^2/s^3].
  /// L above which a change is declared and the loss's variance re-opened [N/s], > gain_min.
  Scalar refine_trigger = 10.0;
  Scalar refine_reopen = 1.0;  ///< Variance added to the loss at a declared change [N^2].
  /// How long before its detection a change is taken to have begun [s] (the detection delay).
  Scalar refine_lead = 0.06;

  /// The table, then gain_max >= gain_min and (refine with adaptive_gains) refine_trigger >
  /// gain_min (FieldError).
  void validate() const;

  static constexpr const char* kSection = "observer";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"adaptive_gains", "", {}}, p.adaptive_gains);
    v(Field{"gain_min", "N/s", Range::positive(1e6)}, p.gain_min);
    v(Field{"gain_max", "N/s", Range::positive(1e6)}, p.gain_max);
    v(Field{"gain_rise", "N/s^2", Range::non_negative(1e7)}, p.gain_rise);
    v(Field{"gain_decay", "1/s", Range::non_negative(1e4)}, p.gain_decay);
    v(Field{"gain_drop", "", Range::closed(0.0, 1.0)}, p.gain_drop);
    v(Field{"alpha_factor", "", Range::closed(1.5, 100.0)}, p.alpha_factor);
    v(Field{"band", "N s", Range::positive(100.0)}, p.band);
    v(Field{"band_filter", "s", Range::non_negative(1.0)}, p.band_filter_s);
    v(Field{"implicit", "", {}}, p.implicit);
    v(Field{"motor_lag", "", {}}, p.motor_lag);
    v(Field{"motor_time_constant", "s", Range::positive(1.0)}, p.motor_time_constant_s);
    v(Field{"latency_aligned", "", {}}, p.latency_aligned);
    v(Field{"refine", "", {}}, p.refine);
    v(Field{"refine_velocity_noise", "m/s", Range::positive(10.0)}, p.refine_velocity_noise);
    v(Field{"refine_loss_noise", "N^2/s", Range::non_negative(1e6)}, p.refine_loss_noise);
    v(Field{"refine_rate_noise", "N^2/s^3", Range::non_negative(1e6)}, p.refine_rate_noise);
    v(Field{"refine_trigger", "N/s", Range::positive(1e6)}, p.refine_trigger);
    v(Field{"refine_reopen", "N^2", Range::non_negative(1e6)}, p.refine_reopen);
    v(Field{"refine_lead", "s", Range::closed(0.0, 1.0)}, p.refine_lead);
  }
};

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
  /// The design (the paper's by default). Not in the table: the scenario key observer.design is a
  /// name; the adaptive table below is read and written only for design: adaptive.
  ObserverDesign design = ObserverDesign::kPaper;
  AdaptiveObserverParams adaptive;  ///< Used by design: adaptive only.

  /// Remark 1 applied to (8): alpha = 1.5 sqrt(f̄1), beta = 1.1 f̄1 for a fault-rate bound f̄1 [N/s].
  static ObserverParams from_fault_rate_bound(Scalar f1_bar_N_per_s);

  /// The table (and the adaptive one for design: adaptive); throws fields::FieldError
  /// ("observer.beta: -1 is out of range (allowed ...)").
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
  /// How old v_W, euler are [s] (>= 0; design: adaptive with latency_aligned uses it).
  Scalar sample_age_s = 0.0;
  /// False when v_W, euler are the sample of an earlier step held (design: adaptive does not
  /// correct twice with one sample; the paper's design ignores it).
  bool fresh = true;
};

struct ObserverOutput {
  Scalar f_loss_hat_N = 0.0;  ///< f̂_loss [N] of (8a).
  Scalar e_v_Ns = 0.0;        ///< e_v = M (v̂ - v_z^B) [N s = kg m/s].
  Scalar v1_N = 0.0;          ///< Integral part v1 of (8) [N]; equals f̂_loss - alpha sig(e_v).
  Scalar v_hat_z = 0.0;       ///< Predicted body-z velocity v̂ [m/s].
  /// The gain bound L [N/s] that alpha and beta follow (adaptive, adaptive_gains); else 0.
  Scalar gain_L = 0.0;
  /// The loss the controller compensates in (13a) [N]: v1 (design paper), f̂_loss (adaptive).
  Scalar compensated_N = 0.0;
};

class ThrustLossObserver {
 public:
  explicit ThrustLossObserver(const VehicleModel& model = {}, const ObserverParams& params = {});

  /// Forgets the state; the next update() re-initialises from its measurement.
  void reset() noexcept;

  /// One step of (7)-(8) in the design's order documented above. dt [s] > 0.
  /// Returns false (and changes nothing) on non-finite input or a bad dt.
  bool update(const ObserverInput& in, Scalar dt) noexcept;
  /// The same, with the sines and cosines of in.euler already computed (shared with the
  /// controller inside one step); `trig` must be EulerTrig(in.euler).
  bool update(const ObserverInput& in, const math::EulerTrig& trig, Scalar dt) noexcept;

  [[nodiscard]] const ObserverOutput& output() const noexcept { return out_; }
  [[nodiscard]] const ObserverParams& params() const noexcept { return params_; }
  [[nodiscard]] const VehicleModel& model() const noexcept { return model_; }
  [[nodiscard]] bool initialized() const noexcept { return initialized_; }

  /// Predictions kept for latency_aligned: ages up to (kHistory - 1) dt are interpolated, older
  /// samples are compared with the oldest prediction kept (0.635 s at 200 Hz).
  static constexpr int kHistory = 128;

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

  // design: adaptive
  bool update_adaptive(const ObserverInput& in, Scalar v_z_B, Scalar a_known, Scalar dt) noexcept;
  /// The prediction of `age` seconds ago, v_now being this step's (ring of kHistory steps of dt,
  /// linear between steps; older than the ring: its oldest entry).
  [[nodiscard]] Scalar predicted_at(Scalar age, Scalar dt, Scalar v_now) const noexcept;
  Scalar f_act_ = 0.0;             // the thrust the motors make (motor_lag)
  Scalar gain_L_ = 0.0;            // L
  Scalar since_correction_ = 0.0;  // h_c [s]
  Scalar e_ = 0.0;                 // e of the last correction [N s]
  Scalar e_filtered_ = 0.0;        // ē
  Scalar offset_ = 0.0;            // sum of all corrections [m/s]: v̂_j = history_[j] + offset_
  /// E: the state x = [d, f, r] (d = M (v̂_E - v̂) [N s], the refined loss f [N], its rate r
  /// [N/s]) and the six entries of its symmetric covariance, updated entry by entry (F is
  /// upper triangular and H picks d: a third of the work of 3 x 3 products).
  struct Refinement {
    Scalar d = 0.0, f = 0.0, r = 0.0;
    Scalar p_dd = 0.0, p_df = 0.0, p_dr = 0.0, p_ff = 0.0, p_fr = 0.0, p_rr = 0.0;
    /// Over h with (7)'s loss v1: x <- F x + [h v1, 0, 0], P <- F P F^T + diag(0, q_f, q_r) h,
    /// F = [[1, -h, -h^2/2], [0, 1, h], [0, 0, 1]].
    void predict(Scalar h, Scalar v1, Scalar q_f, Scalar q_r) noexcept;
    /// P += var g g^T, g = [-lead, 1, 0].
    void reopen(Scalar var, Scalar lead) noexcept;
    /// The measurement d + n (E[n^2] = noise_var) has the innovation `innovation`.
    void correct(Scalar innovation, Scalar noise_var) noexcept;
    [[nodiscard]] bool finite() const noexcept;
  };
  Refinement refine_{};
  /// exp(-rate h) for a fixed rate, remembering the last two h: a step's exponentials depend on
  /// dt and on the time since the last correction, which take one or two values at fixed rates.
  struct DecayMemo {
    Scalar rate = 0.0;
    Scalar h[2] = {0.0, 0.0};
    Scalar value[2] = {1.0, 1.0};
    int next = 0;
    Scalar operator()(Scalar step) noexcept;
  };
  DecayMemo decay_lag_{}, decay_filter_{}, decay_gain_{};
  Scalar inv_mass_ = 0.0;
  Scalar refine_noise_var_ = 0.0;  // E: (M refine_velocity_noise)^2 [(N s)^2]
  std::array<Scalar, kHistory> history_{};
  int head_ = 0;    // index of v̂_k in history_
  int filled_ = 0;  // entries of history_ in use
};

}  // namespace supertwist::control
