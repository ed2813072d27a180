// `supertwist observe-demo`: runs the thrust-loss observer (7)-(8) alone on a synthetic flight and
// reports how fast and how well it converged. The "vehicle" hovers level; its vertical velocity is
// integrated finely (RK4, 0.1 ms) from (1b) with the paper's lift and drag; the thrust is set by a
// simple vertical damper that knows nothing of the fault (so the vehicle sinks at f_loss / 2M
// once the loss is on, and the loss shows up in the motion
// exactly as in (4)). The observer runs at 200 Hz on the sampled velocity and the held thrust.
//
// The figures follow the experiment summary's definitions (experiment/summary.hpp): an onset
// faster than the observer's beta (size / ramp > beta) is abrupt, and converged at t_c when the
// 0.25 s trailing mean of f_loss - f̂_loss stays within ±5 % of the loss from t_c to the end of the
// flight, for at least 2 s and at least as long as it took to get there; a slower onset is gradual:
// convergence is not defined there (the estimate tracks the loss from the start) and the tracking
// error from the onset is reported.
#include <cmath>
#include <cstdio>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "supertwist/commands.hpp"
#include "supertwist/control/thrust_loss_observer.hpp"
#include "supertwist/experiment/summary.hpp"
#include "supertwist/math/aerodynamics.hpp"

namespace supertwist::cli {
namespace {

struct DemoOptions {
  double duration = 30.0;     // [s]
  double onset = 5.0;         // [s]
  double accel_loss = 1.0;    // [m/s^2], f_loss = M * accel_loss (the paper's 1.0 m/s^2)
  double ramp = 0.1;          // [s] abrupt fault ramp
  double velocity_noise = 0;  // [m/s] sigma of the measured velocity
  unsigned seed = 1;
};

struct DemoResult {
  bool abrupt = true;                      // size / ramp > beta
  std::optional<double> convergence_time;  // [s] after onset; abrupt and converged only
  std::optional<double> rms_error;         // [N] abrupt: after convergence; gradual: from the onset
  std::optional<double> max_error;         // [N] over the same interval
};

DemoResult run_demo(const DemoOptions& o, double ramp) {
  const control::VehicleModel model;
  control::ThrustLossObserver obs(model);
  const double M = model.mass_kg, dt = 0.005;
  const int sub = 50;
  const double h = dt / sub;
  const double size = M * o.accel_loss;
  auto loss = [&](double t) {
    return t < o.onset ? 0.0 : size * std::min(1.0, (t - o.onset) / ramp);
  };
  auto accel = [&](double t, double v, double f_th) {
    const Vec3 v_W(0.0, 0.0, v);
    return (f_th - loss(t) - math::aero_force_W(v_W, model.aero).z()) / M - model.gravity;
  };
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  double v = 0.0, f_prev = M * model.gravity;
  const int steps = static_cast<int>(o.duration / dt);
  const int window = 50;  // 0.25 s moving average, as the experiment summary uses
  std::vector<double> t_s, err_s, avg_s;
  double acc = 0.0;
  std::deque<double> win;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    control::ObserverInput in;
    in.v_W = Vec3(0.0, 0.0, v + o.velocity_noise * noise(rng));
    in.f_th_N = f_prev;
    obs.update(in, dt);
    const double e = loss(t) - obs.output().f_loss_hat_N;
    win.push_back(e);
    acc += e;
    if (static_cast<int>(win.size()) > window) {
      acc -= win.front();
      win.pop_front();
    }
    t_s.push_back(t);
    err_s.push_back(e);
    avg_s.push_back(acc / static_cast<double>(win.size()));
    // The damper balances weight, lift and drag (it knows the model, not the fault).
    const double aero_z = math::aero_force_W(Vec3(0.0, 0.0, v), model.aero).z();
    const double f_th = M * (model.gravity - 2.0 * v) + aero_z + 0.3 * std::sin(0.8 * t);
    for (int j = 0; j < sub; ++j) {
      const double tj = t + j * h;
      const double k1 = accel(tj, v, f_th), k2 = accel(tj + h / 2, v + h / 2 * k1, f_th);
      const double k3 = accel(tj + h / 2, v + h / 2 * k2, f_th),
                   k4 = accel(tj + h, v + h * k3, f_th);
      v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    f_prev = f_th;
  }
  DemoResult r;
  r.abrupt = size / ramp > obs.params().beta;
  auto error_from = [&](std::size_t from) {
    double sq = 0.0, mx = 0.0;
    for (std::size_t i = from; i < t_s.size(); ++i) {
      sq += err_s[i] * err_s[i];
      mx = std::max(mx, std::abs(err_s[i]));
    }
    if (from < t_s.size()) {
      r.rms_error = std::sqrt(sq / static_cast<double>(t_s.size() - from));
      r.max_error = mx;
    }
  };
  if (!r.abrupt) {
    std::size_t from = 0;
    while (from < t_s.size() && t_s[from] < o.onset) ++from;
    error_from(from);
    return r;
  }
  // The last sample outside the band decides; then held long enough before the end.
  std::size_t conv = t_s.size();
  for (std::size_t i = t_s.size(); i-- > 0 && t_s[i] >= o.onset;) {
    if (std::abs(avg_s[i]) > 0.05 * size) break;
    conv = i;
  }
  if (conv < t_s.size() &&
      experiment::held_long_enough(t_s[conv] - o.onset, o.duration - t_s[conv])) {
    r.convergence_time = t_s[conv] - o.onset;
    error_from(conv);
  }
  return r;
}

}  // namespace

void register_observe_demo(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "observe-demo",
      "Run the thrust-loss observer alone on a synthetic hover with an abrupt and a gradual loss,\n"
      "and print its convergence time and accuracy (paper defaults: alpha 1.30, beta 0.825).\n"
      "Abrupt (the loss comes on faster than beta N/s): converged when the 0.25 s mean error "
      "stays\n"
      "within 5 % of the loss until the end, for at least 2 s and as long as it took to get "
      "there.\n"
      "Gradual (ramp = loss / 0.5 N/s): tracked from the start, so no convergence time; the RMS\n"
      "and max error from the onset.\n"
      "Exit status 1 when the abrupt case does not converge.");
  const CLI::Validator finite = finite_number();
  cmd->add_option("--duration", opts->duration, "Flight length [s]")
      ->type_name("SECONDS")
      ->capture_default_str()
      ->check(finite)
      ->check((CLI::Range(5.0, 3600.0)));
  cmd->add_option("--onset", opts->onset, "Fault onset [s], at least 2 s before the end")
      ->type_name("SECONDS")
      ->capture_default_str()
      ->check(finite)
      ->check((CLI::Range(0.0, 3600.0)));
  cmd->add_option("--loss", opts->accel_loss, "Loss size as an acceleration [m/s²] (f_loss = M a)")
      ->type_name("ACCEL")
      ->capture_default_str()
      ->check(finite)
      ->check((CLI::Range(0.01, 9.0)));
  cmd->add_option("--ramp", opts->ramp, "Ramp time of the abrupt fault [s]")
      ->type_name("SECONDS")
      ->capture_default_str()
      ->check(finite)
      ->check((CLI::Range(1e-3, 10.0)));
  cmd->add_option("--velocity-noise", opts->velocity_noise,
                  "Sigma of the velocity measurement [m/s]")
      ->type_name("M/S")
      ->capture_default_str()
      ->check(finite)
      ->check((CLI::Range(0.0, 1.0)));
  cmd->add_option("--seed", opts->seed, "Seed of the noise generator")
      ->type_name("N")
      ->capture_default_str();
  cmd->callback([opts, &exit_code]() {
    if (opts->onset >= opts->duration - 2.0) {
      throw CLI::ValidationError("--onset", "must be at least 2 s before the end of --duration");
    }
    const control::ObserverParams params;
    const double size = 0.80 * opts->accel_loss;
    std::printf(
        "Thrust-loss observer on a synthetic hover (M = 0.80 kg, 200 Hz, alpha %.2f, beta %.3f "
        "N/s)\n",
        params.alpha, params.beta);
    std::printf("loss %.3f N from t = %.1f s, velocity noise %.3f m/s\n\n", size, opts->onset,
                opts->velocity_noise);
    const double gradual = std::max(opts->ramp, size / 0.5);  // 0.5 N/s < f̄1 = 0.75 N/s
    bool ok = true;
    for (const double ramp : {opts->ramp, gradual}) {
      const DemoResult r = run_demo(*opts, ramp);
      std::printf("%-7s (ramp %5.2f s, %.2f N/s %s beta): ", r.abrupt ? "abrupt" : "gradual", ramp,
                  size / ramp, r.abrupt ? ">" : "<=");
      if (r.abrupt) {
        if (!r.convergence_time) {
          std::printf(
              "not converged (the 0.25 s mean error did not stay within 5 %% long enough)\n");
          ok = false;
          continue;
        }
        std::printf(
            "converged in %.3f s (0.25 s mean error within 5 %% to the end), then RMS error %.4f N "
            "(%.2f %%), "
            "max %.4f N\n",
            *r.convergence_time, *r.rms_error, 100.0 * *r.rms_error / size, *r.max_error);
      } else {
        std::printf(
            "convergence n/a (gradual onset: tracked from the start); error from the onset: RMS "
            "%.4f N "
            "(%.2f %%), max %.4f N\n",
            r.rms_error.value_or(0.0), 100.0 * r.rms_error.value_or(0.0) / size,
            r.max_error.value_or(0.0));
      }
    }
    exit_code = ok ? kExitOk : kExitFailed;
  });
}

}  // namespace supertwist::cli
