// Yardsticks: what the simplest code doing the same job costs, so that every `make bench` shows
// ours beside it as a ratio from the same run (bench_main.cpp prints the table).
//   BM_YardstickFlight60s  a bare 60 s flight of the paper's circle: a rigid body (position,
//                          velocity, attitude quaternion, body rates; gravity, thrust along body z,
//                          body torque, gyroscopic term) integrated by classic RK4 at 1 kHz, and
//                          the geometric SE(3) controller of Lee, Leok and McClamroch (2010) at
//                          200 Hz on the exact state. No motors, mixer, rate loop, sensors, noise,
//                          fault, observer or log. Compare with BM_Flight60s.
//   BM_YardstickSE3Step    one step of that SE(3) controller (position and attitude errors, the
//                          thrust and the torque) on the same precomputed states as
//                          BM_ControlStep's. Compare with BM_ControlStep.
// Written here from the paper's equations, as plainly as the job allows: fixed-size Eigen, no
// virtual calls, nothing cached between steps beyond the state.
#include <benchmark/benchmark.h>

#include <cmath>

#include "supertwist/control/reference/trajectory.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/types.hpp"

namespace {

using namespace supertwist;

/// The paper's assumed vehicle (VehicleParams' defaults).
struct Body {
  Scalar m = 0.80, g = kGravity;
  Vec3 J{2.8e-3, 2.8e-3, 5.0e-3};
};

struct RigidState {
  Vec3 x = Vec3::Zero(), v = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 w = Vec3::Zero();
};

struct Wrench {
  Scalar f = 0.0;           ///< Thrust along body z [N]
  Vec3 tau = Vec3::Zero();  ///< Body torque [N m]
};

/// Lee, Leok, McClamroch, "Geometric tracking control of a quadrotor UAV on SE(3)", CDC 2010, in
/// our frames (world z up, thrust +f R e3): F = -kx ex - kv ev + m g e3 + m a_d, f = F . R e3,
/// R_d from b3 = F/|F| and the yaw heading, eR = vee(R_d^T R - R^T R_d)/2, eW = w (W_d = 0),
/// tau = -kR eR - kW eW + w x J w.
class Se3Controller {
 public:
  explicit Se3Controller(const Body& b) : b_(b) {
    // Position: 2 rad/s, damping 0.9; attitude: 20 rad/s, damping 0.9 (per unit mass / inertia).
    kx_ = 4.0 * b.m;
    kv_ = 3.6 * b.m;
    kR_ = 400.0 * b.J;
    kW_ = 36.0 * b.J;
  }
  [[nodiscard]] Wrench step(const RigidState& s, const control::TrajectoryPoint& r) const noexcept {
    const Mat3 R = s.q.toRotationMatrix();
    const Vec3 F = -kx_ * (s.x - r.position) - kv_ * (s.v - r.velocity) +
                   b_.m * (r.acceleration + b_.g * Vec3::UnitZ());
    Wrench u;
    u.f = F.dot(R.col(2));
    const Vec3 b3 = F.normalized();
    const Vec3 b1c(std::cos(r.yaw), std::sin(r.yaw), 0.0);
    const Vec3 b2 = b3.cross(b1c).normalized();
    Mat3 Rd;
    Rd << b2.cross(b3), b2, b3;
    const Mat3 E = 0.5 * (Rd.transpose() * R - R.transpose() * Rd);
    const Vec3 eR(E(2, 1), E(0, 2), E(1, 0));
    u.tau = -kR_.cwiseProduct(eR) - kW_.cwiseProduct(s.w) + s.w.cross(b_.J.cwiseProduct(s.w));
    return u;
  }

 private:
  Body b_;
  Scalar kx_, kv_;
  Vec3 kR_, kW_;
};

/// The state's time derivative, as four vectors (the quaternion's as its coefficients).
struct Derivative {
  Vec3 x, v;
  Vec4 q;
  Vec3 w;
};

Derivative derivative(const Body& b, const RigidState& s, const Wrench& u) noexcept {
  Derivative d;
  d.x = s.v;
  d.v = (u.f / b.m) * (s.q * Vec3::UnitZ()) - b.g * Vec3::UnitZ();
  const Quat wq(0.0, s.w.x(), s.w.y(), s.w.z());
  d.q = 0.5 * (s.q * wq).coeffs();
  d.w = (u.tau - s.w.cross(b.J.cwiseProduct(s.w))).cwiseQuotient(b.J);
  return d;
}

RigidState advanced(const RigidState& s, const Derivative& d, Scalar h) noexcept {
  RigidState o;
  o.x = s.x + h * d.x;
  o.v = s.v + h * d.v;
  o.q.coeffs() = s.q.coeffs() + h * d.q;
  o.w = s.w + h * d.w;
  return o;
}

void rk4(const Body& b, RigidState& s, const Wrench& u, Scalar h) noexcept {
  const Derivative k1 = derivative(b, s, u);
  const Derivative k2 = derivative(b, advanced(s, k1, h / 2), u);
  const Derivative k3 = derivative(b, advanced(s, k2, h / 2), u);
  const Derivative k4 = derivative(b, advanced(s, k3, h), u);
  s.x += h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
  s.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
  s.q.coeffs() += h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q);
  s.q.normalize();
  s.w += h / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
}

void BM_YardstickFlight60s(benchmark::State& state) {
  const Body b;
  const Se3Controller ctl(b);
  const control::CircleTrajectory circle;
  Scalar sq = 0.0;
  long n = 0;
  for (auto _ : state) {
    RigidState s;
    s.x = circle.sample(0.0).position;
    Wrench u;
    sq = 0.0;
    n = 0;
    for (int k = 0; k < 60000; ++k) {
      if (k % 5 == 0) {
        const control::TrajectoryPoint r = circle.sample(k * 1e-3);
        u = ctl.step(s, r);
        sq += (s.x - r.position).squaredNorm();
        ++n;
      }
      rk4(b, s, u, 1e-3);
    }
    benchmark::DoNotOptimize(s);
  }
  // It flies: the RMS tracking error over the flight (the start from rest onto the circle in it).
  state.counters["rms_e_m"] = std::sqrt(sq / static_cast<Scalar>(n));
}
BENCHMARK(BM_YardstickFlight60s)->Unit(benchmark::kMillisecond);

void BM_YardstickSE3Step(benchmark::State& state) {
  const Body b;
  const Se3Controller ctl(b);
  const control::CircleTrajectory circle;
  constexpr int kN = 1024;
  static RigidState states[kN];
  static control::TrajectoryPoint refs[kN];
  // The same states as BM_ControlStep's inputs (control_bench.cpp): near the circle.
  for (int i = 0; i < kN; ++i) {
    const Scalar t = i * 0.005;
    refs[i] = circle.sample(t);
    RigidState& s = states[i];
    s.x = refs[i].position +
          Vec3(0.01 * std::sin(7.0 * t), 0.01 * std::cos(5.0 * t), 0.005 * std::sin(3.0 * t));
    s.v = refs[i].velocity + Vec3(0.02 * std::cos(4.0 * t), 0.01, -0.01 * std::sin(9.0 * t));
    s.q = math::quaternion_from_euler(
        Vec3(0.02 * std::sin(t), 0.025 * std::cos(t), 0.001 * std::sin(2.0 * t)));
    s.w = Vec3(0.05 * std::cos(3.0 * t), -0.04, 0.01);
  }
  int i = 0;
  for (auto _ : state) {
    const Wrench u = ctl.step(states[i], refs[i]);
    benchmark::DoNotOptimize(u);
    i = (i + 1) & (kN - 1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_YardstickSE3Step);

}  // namespace
