// Sensors of the simulated vehicle: motion capture (position, attitude and a velocity estimate)
// sampled at the mocap rate with noise and a fixed latency, and a gyro at the inner-loop rate.
//
// Defaults: mocap sigma 1 mm and 0.2 deg (typical of a Vicon/OptiTrack room), 10 ms
// latency, velocity-estimate sigma 1 cm/s (about what an autopilot's estimator fusing 120 Hz mocap
// with its IMU delivers); gyro white noise sigma 0.005 rad/s per sample at 1 kHz (ASSUMED; an
// ICM-42688/BMI088-class MEMS gyro has a noise density of ~0.004-0.014 deg/s/sqrt(Hz), i.e.
// 0.002-0.008 rad/s at a 1 kHz sample rate with ~500 Hz bandwidth). No gyro bias.
// Attitude noise is a small random rotation: q_meas = q_true ⊗ exp(delta/2), delta ~ N(0, sigma^2
// I) in the body frame. Every sigma may be 0 (noise off, and then no random number is drawn). The
// latency is implemented by a fixed-capacity ring buffer: no heap in a step.
#pragma once

#include <array>
#include <cstdint>

#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"
#include "supertwist/sim/random.hpp"

namespace supertwist::sim {

struct MocapParams {
  Scalar position_sigma_m = 1e-3;                 ///< [m], >= 0.
  Scalar attitude_sigma_rad = 0.2 * kPi / 180.0;  ///< Per body axis [rad], >= 0.
  Scalar velocity_sigma_mps = 0.01;               ///< Velocity estimate [m/s], >= 0.
  Scalar latency_s = 0.010;                       ///< Delivery delay [s], >= 0 (rounded to ticks).
  void validate() const;  ///< The table; throws fields::FieldError ("sensors.latency").

  static constexpr const char* kSection = "sensors";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"position_noise", "m", Range::non_negative(1.0)}, p.position_sigma_m);
    v(Field{"attitude_noise_deg", "deg", Range::non_negative(10.0), fields::kDegree},
      p.attitude_sigma_rad);
    v(Field{"velocity_noise", "m/s", Range::non_negative(10.0)}, p.velocity_sigma_mps);
    v(Field{"latency", "s", Range::non_negative(0.25)}, p.latency_s);
  }
};

struct GyroParams {
  Scalar sigma_radps = 0.005;  ///< White noise per sample [rad/s], >= 0. ASSUMED (see above).
  void validate() const;       ///< The table; throws fields::FieldError ("sensors.gyro_noise").

  static constexpr const char* kSection = "sensors";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    v(fields::Field{"gyro_noise", "rad/s", fields::Range::non_negative(10.0)}, p.sigma_radps);
  }
};

struct SensorParams {
  MocapParams mocap;
  GyroParams gyro;
  /// All noise off (sigma 0), latency kept.
  static SensorParams noiseless() noexcept;
  void validate() const;

  /// One section "sensors": the mocap's fields, then the gyro's.
  static constexpr const char* kSection = "sensors";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    MocapParams::visit_fields(p.mocap, v);
    GyroParams::visit_fields(p.gyro, v);
  }
};

/// One motion-capture sample (with the estimator's velocity).
struct MocapSample {
  std::int64_t tick = 0;    ///< Physics tick at which the vehicle was observed.
  Vec3 x_W = Vec3::Zero();  ///< [m]
  Vec3 v_W = Vec3::Zero();  ///< [m/s]
  Quat q_WB = Quat::Identity();
  Vec3 euler = Vec3::Zero();  ///< Phi of (2a) from q_WB [rad] (filled on delivery).
};

/// Motion capture with noise and latency. sample() at mocap ticks, deliver() every tick.
class Mocap {
 public:
  static constexpr int kCapacity = 64;  ///< Samples in flight; latency * rate must stay below it.

  Mocap(const MocapParams& p, int physics_hz, int mocap_hz);
  /// Throws fields::FieldError ("sensors.latency") if the latency at these rates would hold more
  /// samples in flight than the queue has room for.
  static void check_latency(const MocapParams& p, int physics_hz, int mocap_hz);
  /// Starts with `initial` already delivered (the stream is running before t = 0).
  void reset(const MocapSample& initial) noexcept;
  /// Observes the true state at `tick`, adds noise, queues it for delivery.
  void sample(std::int64_t tick, const Vec3& x_W, const Vec3& v_W, const Quat& q_WB,
              Random& rng) noexcept;
  /// Delivers every queued sample whose latency has elapsed at `tick`. Returns true if one did.
  bool deliver(std::int64_t tick) noexcept;
  /// The latest delivered sample (held until the next one).
  [[nodiscard]] const MocapSample& latest() const noexcept { return latest_; }
  [[nodiscard]] std::int64_t latency_ticks() const noexcept { return latency_ticks_; }

 private:
  MocapParams p_;
  std::int64_t latency_ticks_;
  std::array<MocapSample, kCapacity> queue_{};
  int head_ = 0;  // oldest queued
  int size_ = 0;
  MocapSample latest_{};
};

}  // namespace supertwist::sim
