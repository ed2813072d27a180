#include "supertwist/sim/sensors.hpp"

#include <cmath>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/rotation.hpp"

namespace supertwist::sim {

void MocapParams::validate() const { fields::check_fields(*this); }

void GyroParams::validate() const { fields::check_fields(*this); }

SensorParams SensorParams::noiseless() noexcept {
  SensorParams s;
  s.mocap.position_sigma_m = 0.0;
  s.mocap.attitude_sigma_rad = 0.0;
  s.mocap.velocity_sigma_mps = 0.0;
  s.gyro.sigma_radps = 0.0;
  return s;
}

void SensorParams::validate() const {
  mocap.validate();
  gyro.validate();
}

Mocap::Mocap(const MocapParams& p, int physics_hz, int mocap_hz) : p_(p) {
  p_.validate();
  check_latency(p_, physics_hz, mocap_hz);
  latency_ticks_ = static_cast<std::int64_t>(std::llround(p_.latency_s * physics_hz));
}

void Mocap::check_latency(const MocapParams& p, int physics_hz, int mocap_hz) {
  // Samples in flight: at most latency * mocap rate + 1 (+1 for the one being queued).
  const auto ticks = static_cast<std::int64_t>(std::llround(p.latency_s * physics_hz));
  const Scalar in_flight = static_cast<Scalar>(ticks) * mocap_hz / physics_hz + 2.0;
  if (in_flight > kCapacity) {
    throw fields::FieldError(
        fields::full_key(MocapParams::kSection, "latency"),
        check::format_value(p.latency_s) + " s at rates.mocap " + std::to_string(mocap_hz) +
            " Hz holds too many samples (allowed: latency * rates.mocap below " +
            std::to_string(kCapacity - 2) + ")");
  }
}

void Mocap::reset(const MocapSample& initial) noexcept {
  head_ = 0;
  size_ = 0;
  latest_ = initial;
  latest_.euler = math::euler_from_quaternion(latest_.q_WB);
}

void Mocap::sample(std::int64_t tick, const Vec3& x_W, const Vec3& v_W, const Quat& q_WB,
                   Random& rng) noexcept {
  MocapSample s;
  s.tick = tick;
  s.x_W = x_W;
  s.v_W = v_W;
  s.q_WB = q_WB;
  if (p_.position_sigma_m > 0.0) {
    for (int i = 0; i < 3; ++i) s.x_W(i) += rng.normal(p_.position_sigma_m);
  }
  if (p_.attitude_sigma_rad > 0.0) {
    Vec3 d;
    for (int i = 0; i < 3; ++i) d(i) = rng.normal(p_.attitude_sigma_rad);
    const Scalar angle = d.norm();
    if (angle > 0.0) s.q_WB = q_WB * Quat(Eigen::AngleAxis<Scalar>(angle, d / angle));
  }
  if (p_.velocity_sigma_mps > 0.0) {
    for (int i = 0; i < 3; ++i) s.v_W(i) += rng.normal(p_.velocity_sigma_mps);
  }
  if (size_ == kCapacity) {  // cannot happen with a validated latency; drop the oldest
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  queue_[(head_ + size_) % kCapacity] = s;
  ++size_;
}

bool Mocap::deliver(std::int64_t tick) noexcept {
  bool delivered = false;
  while (size_ > 0 && queue_[head_].tick + latency_ticks_ <= tick) {
    latest_ = queue_[head_];
    head_ = (head_ + 1) % kCapacity;
    --size_;
    delivered = true;
  }
  if (delivered) latest_.euler = math::euler_from_quaternion(latest_.q_WB);
  return delivered;
}

}  // namespace supertwist::sim
