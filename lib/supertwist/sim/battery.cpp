#include "supertwist/sim/battery.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace supertwist::sim {

namespace {
constexpr std::array<Scalar, 12> kSoc = {0.0, 0.05, 0.1, 0.2, 0.3, 0.4,
                                         0.5, 0.6,  0.7, 0.8, 0.9, 1.0};
constexpr std::array<Scalar, 12> kVoc = {3.27, 3.61, 3.69, 3.73, 3.77, 3.79,
                                         3.82, 3.87, 3.92, 3.98, 4.06, 4.2};
constexpr Scalar kPx4FilterTau = 1.0;  // [s], the cell voltage behind PX4's scale
}  // namespace

Scalar lipo_open_circuit_voltage(Scalar soc) noexcept {
  const Scalar s = std::clamp(soc, 0.0, 1.0);
  std::size_t i = 1;
  while (i + 1 < kSoc.size() && kSoc[i] < s) ++i;
  const Scalar f = (s - kSoc[i - 1]) / (kSoc[i] - kSoc[i - 1]);
  return kVoc[i - 1] + f * (kVoc[i] - kVoc[i - 1]);
}

Battery::Battery(const BatteryParams& p, Scalar hover_thrust_per_motor_N) : p_(p) {
  p_.validate();
  k_ = p_.hover_power_W / (4.0 * std::pow(hover_thrust_per_motor_N, 1.5));
  reset();
}

void Battery::reset() noexcept {
  soc_ = p_.initial_charge;
  used_mAh_ = 0.0;
  started_ = false;
  settle_voltage(0.0);
  cell_filtered_ = cell_voltage();
  scale_ = 1.0;
}

void Battery::settle_voltage(Scalar power_W) noexcept {
  const Scalar v_oc = p_.cells * lipo_open_circuit_voltage(soc_);
  const Scalar r = p_.internal_resistance_ohm;
  // R I^2 - V_oc I + P = 0: the smaller root (the larger is the short circuit). A load beyond
  // V_oc^2 / 4R cannot be drawn: the current of the maximum power point.
  const Scalar disc = v_oc * v_oc - 4.0 * r * power_W;
  if (r <= 0.0) {
    i_ = power_W / v_oc;
  } else {
    i_ = disc > 0.0 ? 2.0 * power_W / (v_oc + std::sqrt(disc)) : v_oc / (2.0 * r);
  }
  v_ = v_oc - i_ * r;
  const Scalar x = v_ / (p_.cells * p_.full_cell_voltage);
  ratio_ = x * x;
}

void Battery::step(const Vec4& F, Scalar dt) noexcept {
  Scalar p = 0.0;
  for (int m = 0; m < 4; ++m) p += std::pow(std::max(F(m), 0.0), 1.5);
  p *= k_;
  if (started_) {
    used_mAh_ += i_ * dt / 3.6;
    soc_ = std::max(0.0, soc_ - i_ * dt / (3.6 * p_.capacity_mAh));
  }
  started_ = true;
  settle_voltage(p);
  if (p_.px4_compensation) {
    cell_filtered_ += (cell_voltage() - cell_filtered_) * (1.0 - std::exp(-dt / kPx4FilterTau));
    scale_ = std::clamp(p_.px4_charged_cell_voltage / cell_filtered_, 1.0, 1.3);
  }
}

}  // namespace supertwist::sim
