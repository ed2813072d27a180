#include "supertwist/sim/wind.hpp"

#include <algorithm>
#include <cmath>

namespace supertwist::sim {

namespace {
constexpr Scalar kFoot = 0.3048;         // [m]
constexpr Scalar kKnot = 1852.0 / 3600;  // [m/s]
constexpr Scalar kSqrt3 = 1.7320508075688772;

/// int_0^h s^k e^{-c s} ds for k = 0, 1, 2 (c >= 0): the series when c h is small (the closed
/// forms cancel there), the closed forms otherwise.
void exp_moments(Scalar c, Scalar h, Scalar& i0, Scalar& i1, Scalar& i2) noexcept {
  const Scalar x = c * h;
  if (x < 0.1) {
    // h^{k+1} sum_n (-x)^n / (n! (n + k + 1)); 8 terms: the first left out is below 1e-12.
    Scalar term = 1.0;  // (-x)^n / n!
    Scalar s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (int n = 0; n < 8; ++n) {
      s0 += term / (n + 1);
      s1 += term / (n + 2);
      s2 += term / (n + 3);
      term *= -x / (n + 1);
    }
    i0 = h * s0;
    i1 = h * h * s1;
    i2 = h * h * h * s2;
    return;
  }
  const Scalar e = std::exp(-x);
  i0 = -std::expm1(-x) / c;
  i1 = (1.0 - e * (1.0 + x)) / (c * c);
  i2 = (2.0 - e * (2.0 + 2.0 * x + x * x)) / (c * c * c);
}
}  // namespace

const char* turbulence_level_name(TurbulenceLevel level) noexcept {
  switch (level) {
    case TurbulenceLevel::kLight:
      return "light";
    case TurbulenceLevel::kModerate:
      return "moderate";
    case TurbulenceLevel::kSevere:
      return "severe";
    case TurbulenceLevel::kExplicit:
      return "explicit";
    case TurbulenceLevel::kNone:
    default:
      return "none";
  }
}

Scalar turbulence_w20_mps(TurbulenceLevel level) noexcept {
  switch (level) {
    case TurbulenceLevel::kLight:
      return 15.0 * kKnot;
    case TurbulenceLevel::kModerate:
      return 30.0 * kKnot;
    case TurbulenceLevel::kSevere:
      return 45.0 * kKnot;
    default:
      return 0.0;
  }
}

DrydenScales low_altitude_dryden(Scalar w20_mps, Scalar height_m) noexcept {
  const Scalar h_ft = std::clamp(height_m / kFoot, 10.0, 1000.0);
  const Scalar k = 0.177 + 0.000823 * h_ft;
  DrydenScales s;
  const Scalar sigma_w = 0.1 * w20_mps;
  const Scalar sigma_uv = sigma_w / std::pow(k, 0.4);
  s.sigma_mps = {sigma_uv, sigma_uv, sigma_w};
  const Scalar l_uv = h_ft / std::pow(k, 1.2) * kFoot;
  s.length_m = {l_uv, l_uv, h_ft * kFoot};
  return s;
}

void WindParams::validate() const {
  fields::check_fields(*this);
  if (turbulence.level == TurbulenceLevel::kExplicit) fields::check_fields(turbulence);
  fields::check_fields(gust);
  if (gust.amplitude_mps > 0.0 && !(gust.direction.norm() > 0.0)) {
    throw fields::FieldError("wind.gust.direction", "must not be [0, 0, 0] (where the gust blows)");
  }
}

std::uint64_t turbulence_seed(std::uint64_t run_seed) noexcept {
  // One SplitMix64 step of the run seed, offset so that it is not the sensors' seed itself.
  std::uint64_t z = run_seed + 0x9e3779b97f4a7c15ULL * 3;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

DrydenStep dryden_step(Scalar pole, Scalar dt) noexcept {
  DrydenStep s;
  const Scalar x = pole * dt;
  s.a = std::exp(-x);
  s.u_noise = std::sqrt(-std::expm1(-2.0 * x));  // sqrt(1 - a^2) without cancellation
  s.phi21 = s.a * x;
  // Q_d = q p^2 [[I0, p I1], [p I1, p^2 I2]] with I_k = int_0^dt s^k e^{-2 p s} ds and, for unit
  // output variance, q = 1 / p.
  Scalar i0 = 0.0, i1 = 0.0, i2 = 0.0;
  exp_moments(2.0 * pole, dt, i0, i1, i2);
  s.q11 = pole * i0;
  s.q12 = pole * pole * i1;
  s.q22 = pole * pole * pole * i2;
  s.l11 = std::sqrt(s.q11);
  s.l21 = s.l11 > 0.0 ? s.q12 / s.l11 : 0.0;
  s.l22 = std::sqrt(std::max(0.0, s.q22 - s.l21 * s.l21));
  return s;
}

Wind::Wind(const WindParams& p, std::uint64_t run_seed) : p_(p), rng_(turbulence_seed(run_seed)) {
  p_.validate();
  if (p_.gust.amplitude_mps > 0.0) gust_dir_ = p_.gust.direction.normalized();
  const Vec3 h(p_.mean_mps.x(), p_.mean_mps.y(), 0.0);
  if (h.norm() > 0.0) u_axis_ = h.normalized();
  v_axis_ = Vec3::UnitZ().cross(u_axis_);
  reset(run_seed);
}

void Wind::reset(std::uint64_t run_seed) noexcept {
  rng_.seed(turbulence_seed(run_seed));
  started_ = false;
  u_ = v1_ = v2_ = w1_ = w2_ = 0.0;
  uvw_.setZero();
  turb_W_.setZero();
  w_W_ = p_.mean_mps;
  if (p_.turbulence.level != TurbulenceLevel::kNone) draw_stationary();
}

void Wind::draw_stationary() noexcept {
  // u ~ N(0, 1); the cascade's stationary covariance is [[1/2, 1/4], [1/4, 1/4]].
  u_ = rng_.normal();
  const Scalar s_half = std::sqrt(0.5), s_eighth = std::sqrt(0.125);
  v1_ = s_half * rng_.normal();
  v2_ = 0.5 * v1_ + s_eighth * rng_.normal();
  w1_ = s_half * rng_.normal();
  w2_ = 0.5 * w1_ + s_eighth * rng_.normal();
}

void Wind::advance(Scalar dt, Scalar airspeed) noexcept {
  const Vec3& L = scales_.length_m;
  const DrydenStep su = dryden_step(airspeed / L.x(), dt);
  u_ = su.a * u_ + su.u_noise * rng_.normal();
  auto cascade = [&](Scalar pole, Scalar& x1, Scalar& x2) {
    const DrydenStep s = dryden_step(pole, dt);
    const Scalar n1 = rng_.normal(), n2 = rng_.normal();
    const Scalar x1_old = x1;
    x1 = s.a * x1 + s.l11 * n1;
    x2 = s.a * x2 + s.phi21 * x1_old + s.l21 * n1 + s.l22 * n2;
  };
  cascade(airspeed / L.y(), v1_, v2_);
  cascade(airspeed / L.z(), w1_, w2_);
}

Scalar Wind::gust(Scalar t) const noexcept {
  const GustParams& g = p_.gust;
  if (!(g.amplitude_mps > 0.0) || t < g.start_s || t > g.start_s + g.length_s) return 0.0;
  return 0.5 * g.amplitude_mps * (1.0 - std::cos(2.0 * kPi * (t - g.start_s) / g.length_s));
}

const Vec3& Wind::update(Scalar t, Scalar dt, Scalar height_m, const Vec3& v_W) noexcept {
  w_W_ = p_.mean_mps;
  if (p_.gust.amplitude_mps > 0.0) w_W_ += gust(t) * gust_dir_;
  if (p_.turbulence.level == TurbulenceLevel::kNone) return w_W_;
  scales_ = p_.turbulence.level == TurbulenceLevel::kExplicit
                ? p_.turbulence.scales
                : low_altitude_dryden(turbulence_w20_mps(p_.turbulence.level), height_m);
  const Scalar airspeed = std::max(kMinDrydenAirspeed, (v_W - p_.mean_mps).norm());
  if (started_) advance(dt, airspeed);
  started_ = true;
  uvw_ = scales_.sigma_mps.cwiseProduct(
      Vec3(u_, kSqrt3 * v1_ + (1.0 - kSqrt3) * v2_, kSqrt3 * w1_ + (1.0 - kSqrt3) * w2_));
  turb_W_ = uvw_.x() * u_axis_ + uvw_.y() * v_axis_ + uvw_.z() * Vec3::UnitZ();
  w_W_ += turb_W_;
  return w_W_;
}

}  // namespace supertwist::sim
