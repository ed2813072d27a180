#include "supertwist/control/state_predictor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "supertwist/math/aerodynamics.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::control {

void CommandHistory::push(const SentCommand& c) noexcept {
  if (size_ > 0 && c.t_ns < nth(size_ - 1).t_ns) return;
  ring_[head_] = c;
  head_ = (head_ + 1) % kCapacity;
  size_ = std::min(size_ + 1, kCapacity);
}

std::size_t CommandHistory::index_at(std::int64_t t_ns) const noexcept {
  // Binary search for the last command sent at or before t_ns.
  std::size_t lo = 0, hi = size_ - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi + 1) / 2;
    if (nth(mid).t_ns <= t_ns)
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

const SentCommand* CommandHistory::at(std::int64_t t_ns) const noexcept {
  return size_ == 0 ? nullptr : &nth(index_at(t_ns));
}

std::int64_t CommandHistory::next_after(std::int64_t t_ns) const noexcept {
  if (size_ == 0) return std::numeric_limits<std::int64_t>::max();
  if (t_ns < nth(0).t_ns) return nth(0).t_ns;
  const std::size_t i = index_at(t_ns) + 1;
  return i < size_ ? nth(i).t_ns : std::numeric_limits<std::int64_t>::max();
}

Measurement predict_state(const VehicleModel& model, const PredictionRequest& r,
                          const CommandHistory& history) noexcept {
  const Measurement& s = r.sample;
  if (history.size() == 0 || r.until_ns <= r.sample_ns || !(r.max_step_s > 0.0)) return s;
  Vec3 x = s.x_W, v = s.v_W;
  Quat q = math::quaternion_from_euler(s.euler);
  Vec3 omega = s.omega_B;
  const Scalar inv_m = 1.0 / model.mass_kg;
  const auto max_step = static_cast<std::int64_t>(r.max_step_s * 1e9);
  std::int64_t t = r.sample_ns;
  while (t < r.until_ns) {
    const std::int64_t sent = t - r.command_delay_ns;
    const SentCommand* c = history.at(sent);
    // Step to the next command's effect, the end, or max_step, whichever comes first.
    std::int64_t next = std::min(r.until_ns, t + max_step);
    const std::int64_t change = history.next_after(sent);
    if (change != std::numeric_limits<std::int64_t>::max() && c->t_ns <= sent) {
      next = std::min(next, change + r.command_delay_ns);
    }
    next = std::max(next, t + 1);
    const Scalar h = static_cast<Scalar>(next - t) * 1e-9;
    if (c->attitude) {
      Quat e = q.conjugate() * c->q_WB_d.normalized();
      if (e.w() < 0) e.coeffs() = -e.coeffs();  // the shorter way round
      omega = r.attitude_gain.cwiseProduct(2.0 * e.vec()) +
              q.conjugate() * (c->yaw_rate * Vec3::UnitZ());
    } else {
      omega = c->omega_B;
    }
    const Vec3 z_B = q * Vec3::UnitZ();
    const Vec3 a = (c->f_th_N - r.f_loss_N) * inv_m * z_B - model.gravity * Vec3::UnitZ() -
                   inv_m * math::aero_force_W(v, model.aero);
    v += h * a;
    x += h * v;
    const Scalar angle = omega.norm() * h;
    if (angle > 0.0)
      q = (q * Quat(Eigen::AngleAxis<Scalar>(angle, omega.normalized()))).normalized();
    t = next;
  }
  Measurement out = s;
  out.x_W = x;
  out.v_W = v;
  out.euler = math::euler_from_quaternion(q);
  out.omega_B = omega;
  if (!math::all_finite(out.x_W) || !math::all_finite(out.v_W) || !math::all_finite(out.euler) ||
      !math::all_finite(out.omega_B)) {
    return s;
  }
  return out;
}

}  // namespace supertwist::control
