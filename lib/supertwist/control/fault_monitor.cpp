#include "supertwist/control/fault_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "supertwist/math/params_check.hpp"

namespace supertwist::control {

namespace {
/// The weight of a new sample in a first-order low-pass of time constant tau over dt (1: no
/// filter). While `elapsed` < tau, a running mean instead: the average of what was seen.
Scalar blend(Scalar dt, Scalar tau, Scalar elapsed = std::numeric_limits<Scalar>::infinity()) {
  const Scalar effective = std::min(tau, elapsed);
  return effective <= 0.0 ? 1.0 : std::min(1.0, dt / (effective + dt));
}
}  // namespace

void AlarmParams::validate() const {
  fields::check_fields(*this);
  if (!(noise_band_s < noise_window_s)) {
    throw fields::FieldError(std::string(kSection) + ".noise_band",
                             check::format_value(noise_band_s) +
                                 " s must be shorter than alarm.noise_window (" +
                                 check::format_value(noise_window_s) + " s)");
  }
}

FaultAlarm::FaultAlarm(const AlarmParams& p, Scalar hover_thrust_N)
    : p_(p), hover_N_(hover_thrust_N) {
  p_.validate();
  if (!(hover_thrust_N > 0.0) || !std::isfinite(hover_thrust_N))
    throw std::invalid_argument("FaultAlarm: the hover thrust must be positive");
  reset();
}

void FaultAlarm::reset() noexcept {
  s_ = AlarmState{};
  elapsed_ = 0.0;
  started_ = false;
  y_ = b_ = m_ = var_ = 0.0;
  above_s_ = below_s_ = 0.0;
}

const AlarmState& FaultAlarm::update(Scalar f_loss_hat_N, Scalar dt) noexcept {
  s_.detected = s_.cleared = false;
  if (!p_.enabled || !std::isfinite(f_loss_hat_N) || !(dt > 0.0) || !std::isfinite(dt)) return s_;
  const Scalar u = f_loss_hat_N / hover_N_;
  if (!started_) {  // the filters start where the signal is
    y_ = b_ = m_ = u;
    started_ = true;
  }
  elapsed_ += dt;
  y_ += blend(dt, p_.filter_s) * (u - y_);
  const bool warm = elapsed_ >= p_.warmup_s;
  const Scalar d = y_ - b_;
  const Scalar n = y_ - m_;
  const Scalar tau = std::max(p_.threshold, p_.noise_factor * std::sqrt(var_));
  const bool pending = s_.raised || d > tau;
  // What the vehicle does anyway, and its noise: learnt only while nothing is (being) detected.
  if (!pending || !warm) {
    b_ += blend(dt, p_.baseline_s, elapsed_) * (y_ - b_);
    if (!warm || std::abs(n) <= tau)
      var_ += blend(dt, p_.noise_window_s, elapsed_) * (n * n - var_);
  }
  m_ += blend(dt, p_.noise_band_s, elapsed_) * (y_ - m_);

  s_.change = d;
  s_.threshold = tau;
  s_.noise = std::sqrt(var_);
  if (!warm) return s_;
  if (!s_.raised) {
    above_s_ = d > tau ? above_s_ + dt : 0.0;
    if (above_s_ >= p_.confirm_s - 1e-9 && d > tau) {
      s_.raised = s_.detected = true;
      s_.size = d;
      ++s_.detections;
      above_s_ = below_s_ = 0.0;
    }
  } else {
    below_s_ = d < p_.clear * tau ? below_s_ + dt : 0.0;
    if (below_s_ >= p_.clear_time_s - 1e-9) {
      s_.raised = false;
      s_.cleared = true;
      above_s_ = below_s_ = 0.0;
    }
  }
  return s_;
}

void FailsafeParams::validate() const {
  fields::check_fields(*this);
  if (!(hover_reserve < thrust_margin) && thrust_margin > 0.0) {
    throw fields::FieldError(std::string(kSection) + ".hover_reserve",
                             check::format_value(hover_reserve) +
                                 " must be less than failsafe.thrust_margin (" +
                                 check::format_value(thrust_margin) + ")");
  }
  if (max_descent_speed_mps < land_speed_mps) {
    throw fields::FieldError(std::string(kSection) + ".max_descent_speed",
                             check::format_value(max_descent_speed_mps) +
                                 " m/s is less than failsafe.land_speed (" +
                                 check::format_value(land_speed_mps) + " m/s)");
  }
}

const char* failsafe_reason_name(FailsafeReason r) noexcept {
  switch (r) {
    case FailsafeReason::kThrustMargin:
      return "thrust_margin";
    case FailsafeReason::kHoverOutOfReach:
      return "hover_out_of_reach";
    case FailsafeReason::kNone:
      break;
  }
  return "none";
}

ThrustMarginMonitor::ThrustMarginMonitor(const FailsafeParams& p, Scalar hover_thrust_N,
                                         Scalar max_thrust_N, Scalar gravity)
    : p_(p), hover_N_(hover_thrust_N), max_N_(max_thrust_N), gravity_(gravity) {
  p_.validate();
  if (!(hover_thrust_N > 0.0) || !std::isfinite(hover_thrust_N) || !(max_thrust_N > 0.0) ||
      !std::isfinite(max_thrust_N) || !(gravity > 0.0) || !std::isfinite(gravity)) {
    throw std::invalid_argument(
        "ThrustMarginMonitor: the hover and maximum thrust and gravity must be positive");
  }
  reset();
}

void ThrustMarginMonitor::reset() noexcept {
  dk_ = 0.0;
  started_ = false;
  margin_ = std::numeric_limits<Scalar>::quiet_NaN();
  below_s_ = 0.0;
  reason_ = FailsafeReason::kNone;
}

bool ThrustMarginMonitor::update(Scalar f_loss_hat_N, Scalar f_th_N, Scalar dt) noexcept {
  if (!std::isfinite(f_loss_hat_N) || !std::isfinite(f_th_N) || !(f_th_N > 1e-6) || !(dt > 0.0) ||
      !std::isfinite(dt)) {
    return false;
  }
  // A loss of effectiveness in [0, 1]: a negative estimate (thrust to spare) promises nothing.
  const Scalar dk = std::clamp(f_loss_hat_N / f_th_N, 0.0, 1.0);
  if (!started_) {
    dk_ = dk;
    started_ = true;
  }
  dk_ += blend(dt, p_.filter_s) * (dk - dk_);
  margin_ = (max_N_ * (1.0 - dk_) - hover_N_) / hover_N_;
  if (!p_.enabled) return false;
  if (triggered()) {
    if (margin_ < p_.hover_reserve) reason_ = FailsafeReason::kHoverOutOfReach;
    return false;
  }
  below_s_ = margin_ < p_.thrust_margin ? below_s_ + dt : 0.0;
  if (below_s_ < p_.confirm_s - 1e-9 || !(margin_ < p_.thrust_margin)) return false;
  reason_ =
      margin_ < p_.hover_reserve ? FailsafeReason::kHoverOutOfReach : FailsafeReason::kThrustMargin;
  return true;
}

Scalar ThrustMarginMonitor::descent_speed(Scalar height_m) const noexcept {
  if (reason_ != FailsafeReason::kHoverOutOfReach) return p_.land_speed_mps;
  const Scalar a = std::max(0.0, std::isfinite(margin_) ? margin_ : 0.0) * gravity_ * p_.braking;
  const Scalar h = std::max(0.0, std::isfinite(height_m) ? height_m : 0.0);
  const Scalar v = std::sqrt(p_.land_speed_mps * p_.land_speed_mps + 2.0 * a * h);
  return std::min(p_.max_descent_speed_mps, v);
}

}  // namespace supertwist::control
