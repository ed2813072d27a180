#include "supertwist/control/thrust_loss_observer.hpp"

#include <algorithm>
#include <cmath>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {

ObserverParams ObserverParams::from_fault_rate_bound(Scalar f1_bar) {
  check::positive("observer.f1_bar", f1_bar);
  ObserverParams base;
  base.alpha = 1.5 * std::sqrt(f1_bar);
  base.beta = 1.1 * f1_bar;
  return base;
}

const char* observer_design_name(ObserverDesign d) noexcept {
  switch (d) {
    case ObserverDesign::kPaper:
      return "paper";
    case ObserverDesign::kAdaptive:
      return "adaptive";
  }
  return "paper";
}

void AdaptiveObserverParams::validate() const {
  fields::check_fields(*this);
  if (gain_max < gain_min) {
    throw fields::FieldError("observer.gain_max", check::format_value(gain_max) +
                                                      " is below observer.gain_min (" +
                                                      check::format_value(gain_min) + ")");
  }
  if (refine && adaptive_gains && !(refine_trigger > gain_min)) {
    throw fields::FieldError(
        "observer.refine_trigger",
        check::format_value(refine_trigger) + " is not above observer.gain_min (" +
            check::format_value(gain_min) + "): every correction would declare a change");
  }
}

void ObserverParams::validate() const {
  fields::check_fields(*this);
  if (design == ObserverDesign::kAdaptive) adaptive.validate();
}

ThrustLossObserver::ThrustLossObserver(const VehicleModel& model, const ObserverParams& params)
    : model_(model), params_(params) {
  model_.validate();
  params_.validate();
  v1_limit_ = params_.v1_limit_ratio * model_.mass_kg * model_.gravity;
  inv_mass_ = 1.0 / model_.mass_kg;
  const Scalar r_meas = model_.mass_kg * params_.adaptive.refine_velocity_noise;
  refine_noise_var_ = r_meas * r_meas;
  const AdaptiveObserverParams& ap = params_.adaptive;
  decay_lag_.rate = 1.0 / ap.motor_time_constant_s;
  decay_filter_.rate = ap.band_filter_s > 0.0 ? 1.0 / ap.band_filter_s : 0.0;
  decay_gain_.rate = ap.gain_decay;
}

void ThrustLossObserver::reset() noexcept {
  initialized_ = false;
  out_ = ObserverOutput{};
  v_hat_ = v1_ = a_known_ = 0.0;
  f_act_ = gain_L_ = since_correction_ = e_ = e_filtered_ = offset_ = 0.0;
  history_.fill(0.0);
  head_ = filled_ = 0;
  refine_ = Refinement{};
}

Scalar ThrustLossObserver::known_acceleration_z(const VehicleModel& m, const ObserverInput& in,
                                                const math::EulerTrig& trig,
                                                Scalar* v_z_B) noexcept {
  const Mat3 R_WB = math::rotation_from_euler(trig);
  const Vec3 v_B = R_WB.transpose() * in.v_W;
  const Vec3 aero_B = math::aero_force_B(R_WB, in.v_W, m.aero);  // D^B + L^B
  if (v_z_B != nullptr) *v_z_B = v_B.z();
  // (4): q v_x^B - p v_y^B - (D_z^B + L_z^B)/M - C_theta C_phi g. R(2,2) = C_theta C_phi.
  return in.omega_B.y() * v_B.x() - in.omega_B.x() * v_B.y() - aero_B.z() / m.mass_kg -
         R_WB(2, 2) * m.gravity;
}

bool ThrustLossObserver::update(const ObserverInput& in, Scalar dt) noexcept {
  return update(in, math::EulerTrig(in.euler), dt);
}

bool ThrustLossObserver::update(const ObserverInput& in, const math::EulerTrig& trig,
                                Scalar dt) noexcept {
  if (!(dt > 0.0) || !math::all_finite_values(dt, in.v_W, in.euler, in.omega_B, in.f_th_N))
    return false;
  const Scalar M = model_.mass_kg;
  Scalar v_z_B = 0.0;
  const Scalar a_known = known_acceleration_z(model_, in, trig, &v_z_B);
  if (params_.design == ObserverDesign::kAdaptive) {
    if (!(in.sample_age_s >= 0.0) || !std::isfinite(in.sample_age_s)) return false;
    return update_adaptive(in, v_z_B, a_known, dt);
  }

  Scalar v_hat = v_hat_;
  Scalar v1 = v1_;
  if (!initialized_) {
    v_hat = v_z_B;
    v1 = params_.initial_loss_N;
  } else {
    // Step 1: explicit Euler of (7) and (8b), right-hand sides frozen at step k-1.
    v_hat += dt * (a_known_ + (in.f_th_N - out_.f_loss_hat_N) / M);
    v1 = math::clamp(v1 + dt * params_.beta * math::sign(out_.e_v_Ns), -v1_limit_, v1_limit_);
  }
  // Steps 2-3: innovation and estimate (8a).
  const Scalar e_v = M * (v_hat - v_z_B);
  const Scalar f_hat = params_.alpha * math::sig(e_v) + v1;
  if (!std::isfinite(e_v) || !std::isfinite(f_hat)) return false;  // keeps the last estimate

  v_hat_ = v_hat;
  v1_ = v1;
  a_known_ = a_known;  // Step 4.
  initialized_ = true;
  out_.e_v_Ns = e_v;
  out_.f_loss_hat_N = f_hat;
  out_.v1_N = v1;
  out_.v_hat_z = v_hat;
  out_.compensated_N = v1;
  return true;
}

Scalar ThrustLossObserver::DecayMemo::operator()(Scalar step) noexcept {
  if (step == h[0]) return value[0];
  if (step == h[1]) return value[1];
  h[next] = step;
  value[next] = std::exp(-rate * step);
  const Scalar v = value[next];
  next = 1 - next;
  return v;
}

void ThrustLossObserver::Refinement::predict(Scalar h, Scalar v1, Scalar q_f, Scalar q_r) noexcept {
  const Scalar q = 0.5 * h * h;
  d += h * (v1 - f) - q * r;
  f += h * r;
  // Rows of F P, then (F P) F^T; P symmetric, so six entries.
  const Scalar r0d = p_dd - h * p_df - q * p_dr, r0f = p_df - h * p_ff - q * p_fr,
               r0r = p_dr - h * p_fr - q * p_rr;
  const Scalar r1f = p_ff + h * p_fr, r1r = p_fr + h * p_rr;
  p_dd = r0d - h * r0f - q * r0r;
  p_df = r0f + h * r0r;
  p_dr = r0r;
  p_ff = r1f + h * r1r + q_f * h;
  p_fr = r1r;
  p_rr += q_r * h;
}

void ThrustLossObserver::Refinement::reopen(Scalar var, Scalar lead) noexcept {
  p_dd += lead * lead * var;
  p_df -= lead * var;
  p_ff += var;
}

void ThrustLossObserver::Refinement::correct(Scalar innovation, Scalar noise_var) noexcept {
  const Scalar inv_s = 1.0 / (p_dd + noise_var);
  const Scalar k_d = p_dd * inv_s, k_f = p_df * inv_s, k_r = p_dr * inv_s;
  d += k_d * innovation;
  f += k_f * innovation;
  r += k_r * innovation;
  // P -= K P.row(0), keeping the symmetric entries (K P.row(0) = P.col(0) P.row(0) / s).
  p_ff -= k_f * p_df;
  p_fr -= k_f * p_dr;
  p_rr -= k_r * p_dr;
  p_dr -= k_d * p_dr;
  p_df -= k_d * p_df;
  p_dd -= k_d * p_dd;
}

bool ThrustLossObserver::Refinement::finite() const noexcept {
  // A NaN or an infinity in any entry makes the sum non-finite (and so would a sum beyond
  // 1e308, which no physical state reaches).
  return std::isfinite(d + f + r + p_dd + p_df + p_dr + p_ff + p_fr + p_rr);
}

Scalar ThrustLossObserver::predicted_at(Scalar age, Scalar dt, Scalar v_now) const noexcept {
  // Step 0 back is v_now (t_k); step i >= 1 back is history_[head_ - (i - 1)] + offset_
  // (t_k - i dt), for i up to filled_.
  static_assert((kHistory & (kHistory - 1)) == 0, "kHistory is a power of two (index mask)");
  const auto back = [&](int i) {
    if (i == 0) return v_now;
    return history_[static_cast<std::size_t>((head_ - (i - 1)) & (kHistory - 1))] + offset_;
  };
  if (!(age > 0.0)) return v_now;  // a sample of this instant (the bridge's, for now)
  const Scalar steps = age / dt;
  if (!(steps < static_cast<Scalar>(filled_))) return back(filled_);
  const int j = static_cast<int>(steps);  // 0 <= steps < filled_
  const Scalar frac = steps - static_cast<Scalar>(j);
  const Scalar a = back(j);
  return a + frac * (back(j + 1) - a);
}

bool ThrustLossObserver::update_adaptive(const ObserverInput& in, Scalar v_z_B, Scalar a_known,
                                         Scalar dt) noexcept {
  const AdaptiveObserverParams& ap = params_.adaptive;
  const Scalar M = model_.mass_kg;
  if (!initialized_) {
    // The first sample starts the prediction where it is (its age is unknown history).
    v_hat_ = v_z_B;
    v1_ = params_.initial_loss_N;
    f_act_ = in.f_th_N;
    gain_L_ = ap.adaptive_gains ? ap.gain_min : 0.0;
    since_correction_ = 0.0;
    e_ = e_filtered_ = offset_ = 0.0;
    history_.fill(v_hat_);
    head_ = 0;
    filled_ = 1;
    a_known_ = a_known;
    // E starts where the pair does: the loss is initial_loss (taken as known: a loss that is
    // there from the start is a change that D declares), no rate, d within the noise.
    refine_ = Refinement{};
    refine_.f = v1_;
    refine_.p_dd = refine_noise_var_;
    initialized_ = true;
    out_ = ObserverOutput{v1_, 0.0, v1_, v_hat_, gain_L_, v1_};
    return true;
  }

  // 1. Propagate (7) over the step with v1 of the last correction (A: the lagged thrust).
  Scalar thrust_integral = dt * in.f_th_N;
  Scalar f_act = in.f_th_N;
  if (ap.motor_lag) {
    const Scalar tau = ap.motor_time_constant_s;
    const Scalar decay = decay_lag_(dt);
    thrust_integral += (f_act_ - in.f_th_N) * tau * (1.0 - decay);
    f_act += (f_act_ - in.f_th_N) * decay;
  }
  Scalar v_hat = v_hat_ + dt * a_known_ + (thrust_integral - dt * v1_) * inv_mass_;
  const Scalar h = since_correction_ + dt;
  // E: the refinement's prediction differs from (7)'s by the loss it subtracts (f + r t instead
  // of v1): d' = v1 - f - r t, f' = r, r' = 0, plus the random walks of f and r.
  Refinement x = refine_;
  if (ap.refine) x.predict(dt, v1_, ap.refine_loss_noise, ap.refine_rate_noise);

  // 2. Correct with a fresh sample, against the prediction of its instant (B).
  Scalar v1 = v1_, e = e_, L = gain_L_, shift = 0.0, e_bar = e_filtered_;
  bool corrected = false;
  if (in.fresh) {
    const Scalar v_then = ap.latency_aligned ? predicted_at(in.sample_age_s, dt, v_hat) : v_hat;
    const Scalar alpha = ap.adaptive_gains ? ap.alpha_factor * std::sqrt(L) : params_.alpha;
    const Scalar beta = ap.adaptive_gains ? 1.1 * L : params_.beta;
    const Scalar p = M * (v_then - v_z_B);
    Scalar s = 0.0;  // the element of Sign(e) that v1 integrates
    if (ap.implicit) {
      // C: e + h alpha sig(e) + h^2 beta s = p, s in Sign(e): closed form.
      const Scalar h2b = h * h * beta;
      if (std::abs(p) <= h2b) {
        e = 0.0;
        s = p / h2b;
      } else {
        const Scalar ha = h * alpha;
        const Scalar root = 0.5 * (-ha + std::sqrt(ha * ha + 4.0 * (std::abs(p) - h2b)));
        s = math::sign(p);
        e = s * root * root;
      }
      shift = (e - p) * inv_mass_;
    } else {
      // Explicit: the correction terms at the innovation itself.
      e = p;
      s = math::sign(p);
      shift = -h * alpha * math::sig(p) / M;
    }
    v1 = math::clamp(v1 + h * beta * s, -v1_limit_, v1_limit_);
    if (ap.adaptive_gains) {  // D
      if (e * e_ < 0.0) L = ap.gain_min + (L - ap.gain_min) * ap.gain_drop;
      e_bar = ap.band_filter_s > 0.0 ? e_bar + (e - e_bar) * (1.0 - decay_filter_(h)) : e;
      if (std::abs(e_bar) > ap.band) {
        L = std::min(L + h * ap.gain_rise, ap.gain_max);
      } else {
        L = ap.gain_min + (L - ap.gain_min) * decay_gain_(h);
      }
    }
    if (ap.refine) {  // E
      // A change declared by D: the loss's variance is re-opened (once per change) as if the
      // change had begun refine_lead seconds ago, so the innovation it has built since is
      // explained by the loss, g = [-lead, 1, 0].
      if (ap.adaptive_gains && L > ap.refine_trigger && x.p_ff < ap.refine_reopen)
        x.reopen(ap.refine_reopen, ap.refine_lead);
      // The measurement is M v_z^B = M v̂_E(t_k - age) + noise: innovation -(p + d).
      x.correct(-(p + x.d), refine_noise_var_);
      x.d -= e - p;  // (7)'s prediction moved by the correction above
    }
    corrected = true;
  }
  const Scalar new_offset = offset_ + shift;
  const Scalar v_hat_out = v_hat + shift;
  if (!std::isfinite(v_hat_out) || !std::isfinite(v1) || !std::isfinite(e) ||
      !std::isfinite(new_offset) || !std::isfinite(L) || !std::isfinite(f_act) || !x.finite())
    return false;  // keeps the last estimate

  // Commit: push v̂_k relative to the offset before this correction (history + offset is the
  // corrected trajectory), then the new offset.
  head_ = (head_ + 1) & (kHistory - 1);
  history_[static_cast<std::size_t>(head_)] = v_hat - offset_;
  filled_ = std::min(filled_ + 1, kHistory);
  offset_ = new_offset;
  v_hat_ = v_hat_out;
  v1_ = v1;
  e_ = e;
  e_filtered_ = e_bar;
  gain_L_ = L;
  f_act_ = f_act;
  since_correction_ = corrected ? 0.0 : h;
  a_known_ = a_known;  // 4.
  refine_ = x;
  const Scalar f_hat = ap.refine ? x.f : v1;
  out_.f_loss_hat_N = f_hat;
  out_.compensated_N = f_hat;
  out_.v1_N = v1;
  out_.e_v_Ns = e;
  out_.v_hat_z = v_hat_out;
  out_.gain_L = L;
  return true;
}

}  // namespace supertwist::control
