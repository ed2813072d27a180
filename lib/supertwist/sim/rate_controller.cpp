#include "supertwist/sim/rate_controller.hpp"

#include <cmath>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::sim {

void RateControllerParams::validate() const { fields::check_fields(*this); }

RateController::RateController(const RateControllerParams& p) : p_(p) { p_.validate(); }

void RateController::reset() noexcept {
  integral_.setZero();
  prev_omega_.setZero();
  d_filtered_.setZero();
  torque_.setZero();
  has_prev_ = false;
}

const Vec3& RateController::update(const Vec3& omega_sp, const Vec3& omega, Scalar dt,
                                   const MixerOutput* sat) noexcept {
  if (!omega_sp.allFinite() || !omega.allFinite() || !std::isfinite(dt) || !(dt > 0.0)) {
    torque_.setZero();
    return torque_;
  }
  if (dt != cached_dt_) {  // first-order low-pass coefficient, recomputed only when dt changes
    const Scalar rc = 1.0 / (2.0 * kPi * p_.d_cutoff_hz);
    lpf_alpha_ = dt / (dt + rc);
    cached_dt_ = dt;
  }
  const Vec3 rate_dot = has_prev_ ? Vec3((omega - prev_omega_) / dt) : Vec3::Zero();
  prev_omega_ = omega;
  has_prev_ = true;
  d_filtered_ += lpf_alpha_ * (rate_dot - d_filtered_);

  const Vec3 e = omega_sp - omega;
  for (int a = 0; a < 3; ++a) {
    // K scales P, I, D and FF as PX4's MC_*RATE_K does (the I gain when integrating).
    torque_(a) = p_.k_gain(a) * (p_.p_gain(a) * e(a) - p_.d_gain(a) * d_filtered_(a) +
                                 p_.ff_gain(a) * omega_sp(a)) +
                 integral_(a);
    torque_(a) = math::clamp(torque_(a), -1.0, 1.0);

    // Anti-windup: do not integrate further into a saturation the mixer reported.
    bool block = false;
    if (sat != nullptr) {
      block =
          (e(a) > 0.0 && sat->saturated_positive(a)) || (e(a) < 0.0 && sat->saturated_negative(a));
    }
    if (!block) {
      // PX4: reduce the I gain for large errors (e.g. during a flip), zero beyond 400 deg/s.
      const Scalar r = e(a) / (400.0 * kPi / 180.0);
      const Scalar i_factor = std::max(0.0, 1.0 - r * r);
      integral_(a) = math::clamp(integral_(a) + i_factor * p_.k_gain(a) * p_.i_gain(a) * e(a) * dt,
                                 -p_.i_limit(a), p_.i_limit(a));
    }
  }
  return torque_;
}

}  // namespace supertwist::sim
