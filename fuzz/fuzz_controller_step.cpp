// Fuzz target: the observer + controller step (control::FaultTolerantController and every
// controller of control::make_outer_loop_controller) with random finite and non-finite inputs.
//
// Input: byte 0 picks the controller (0: FaultTolerantController directly, 1..4: the
// OuterLoopController kinds); then a sequence of steps, each a measurement (x_W, v_W, euler,
// omega_B), a reference (position, velocity, acceleration, yaw), a compensation flag and dt,
// decoded by FuzzInput (mostly plausible values, sometimes NaN / inf / huge / raw bits).
//
// Properties (any violation aborts, so libFuzzer records the input):
//   - update() that returns true leaves a finite command with thrust_norm in [0, 1] and within
//     the normaliser's limits;
//   - update() that returns false leaves the previous command unchanged;
//   - the command is finite at all times (also after reset()).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "fuzz_input.hpp"
#include "supertwist/control/baselines/cascaded_pid_controller.hpp"
#include "supertwist/control/baselines/inertial_sto_controller.hpp"
#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/control/fault_tolerant_controller.hpp"

namespace {

using supertwist::Vec3;
using namespace supertwist::control;

[[noreturn]] void fail(const char* what, int step) {
  std::fprintf(stderr, "fuzz_controller_step: property violated at step %d: %s\n", step, what);
  std::abort();
}

bool finite(const Command& c) {
  return std::isfinite(c.f_th_N) && std::isfinite(c.thrust_norm) && c.euler_d.allFinite() &&
         c.omega_d_B.allFinite() && std::isfinite(c.f_loss_hat_N) && std::isfinite(c.e_v_Ns) &&
         std::isfinite(c.dk_hat);
}

bool same(const Command& a, const Command& b) {
  // Bitwise: "keeps the last command" means exactly the last command.
  return std::memcmp(&a.f_th_N, &b.f_th_N, sizeof a.f_th_N) == 0 &&
         std::memcmp(&a.thrust_norm, &b.thrust_norm, sizeof a.thrust_norm) == 0 &&
         a.euler_d == b.euler_d && a.omega_d_B == b.omega_d_B &&
         std::memcmp(&a.f_loss_hat_N, &b.f_loss_hat_N, sizeof a.f_loss_hat_N) == 0 &&
         std::memcmp(&a.e_v_Ns, &b.e_v_Ns, sizeof a.e_v_Ns) == 0 &&
         std::memcmp(&a.dk_hat, &b.dk_hat, sizeof a.dk_hat) == 0 &&
         a.compensation == b.compensation;
}

Vec3 vec(supertwist::fuzz::FuzzInput& in, double scale) {
  const double x = in.real(scale);
  const double y = in.real(scale);
  const double z = in.real(scale);
  return {x, y, z};
}

// Drives one controller through the steps encoded in `in`. U is FaultTolerantController or
// OuterLoopController (same update/command/normalizer interface).
template <class U>
void drive(U& ctl, const ThrustNormalizerParams& limits, supertwist::fuzz::FuzzInput& in) {
  constexpr int kMaxSteps = 256;
  if (!finite(ctl.command())) fail("initial command not finite", -1);
  for (int step = 0; step < kMaxSteps && !in.empty(); ++step) {
    const std::uint8_t op = in.byte();
    if (op == 0xFF) {  // occasionally reset mid-flight
      ctl.reset();
      if (!finite(ctl.command())) fail("command not finite after reset()", step);
      continue;
    }
    Measurement y;
    y.x_W = vec(in, 5.0);
    y.v_W = vec(in, 5.0);
    y.euler = vec(in, 3.5);
    y.omega_B = vec(in, 10.0);
    TrajectoryPoint ref;
    ref.position = vec(in, 5.0);
    ref.velocity = vec(in, 3.0);
    ref.acceleration = vec(in, 5.0);
    ref.yaw = in.real(3.5);
    const bool compensation = (op & 1U) != 0;
    // dt: mostly the paper's 5 ms, else anything (zero, negative, tiny, huge, non-finite).
    const double dt = (op & 6U) != 0 ? 0.005 : in.real(0.05);

    const Command before = ctl.command();
    const bool ok = ctl.update(y, ref, compensation, dt);
    const Command& c = ctl.command();
    if (ok) {
      if (!finite(c)) fail("update() returned true with a non-finite command", step);
      if (!(c.thrust_norm >= 0.0 && c.thrust_norm <= 1.0)) fail("thrust_norm outside [0, 1]", step);
      if (!(c.thrust_norm >= limits.min_thrust && c.thrust_norm <= limits.max_thrust)) {
        fail("thrust_norm outside the normaliser's limits", step);
      }
    } else if (!same(before, c)) {
      fail("update() returned false but changed the command", step);
    }
    if (!finite(c)) fail("command not finite", step);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  supertwist::fuzz::FuzzInput in(data, size);
  const FaultTolerantControllerParams params{};
  const CascadedPidParams pid{};
  const std::uint8_t which = static_cast<std::uint8_t>(in.byte() % 5U);
  if (which == 0) {
    FaultTolerantController ctl(params);
    drive(ctl, params.normalizer, in);
    return 0;
  }
  static constexpr ControllerKind kKinds[] = {ControllerKind::kStcSto, ControllerKind::kStcOnly,
                                              ControllerKind::kCascadedPid,
                                              ControllerKind::kInertialSto};
  const std::unique_ptr<OuterLoopController> ctl =
      make_outer_loop_controller(kKinds[which - 1], params, pid);
  drive(*ctl, params.normalizer, in);
  return 0;
}
