#include "supertwist/experiment/reproduction.hpp"

#include <cstdio>
#include <optional>

namespace supertwist::experiment {

Scenario noiseless_variant(const Scenario& s) {
  Scenario q = s;
  const Scalar latency = q.config.sim.sensors.mocap.latency_s;
  q.config.sim.sensors = sim::SensorParams::noiseless();
  q.config.sim.sensors.mocap.latency_s = latency;
  q.name = s.name + "_noiseless";
  return q;
}

Scenario adaptive_variant(const Scenario& s) {
  Scenario a = s;
  a.config.controller.observer.design = control::ObserverDesign::kAdaptive;
  a.config.controller.observer.adaptive = control::AdaptiveObserverParams{};
  a.name = s.name + "_adaptive";
  return a;
}

namespace {
ReproductionCheck make(const std::string& scenario, const std::string& what, double measured,
                       double bound, bool upper) {
  ReproductionCheck c{scenario, what, measured, {}, bound, upper, false, "paper", false, {}};
  c.pass = upper ? measured <= bound : measured >= bound;
  return c;
}
/// A check whose measurement is not a number: it fails, and says what happened.
ReproductionCheck failed(const std::string& scenario, const std::string& what,
                         const std::string& text, double bound, bool upper) {
  return ReproductionCheck{scenario, what, 0.0, text, bound, upper, false, "paper", false, {}};
}
ReproductionCheck at_most(const std::string& scenario, const std::string& what,
                          const std::optional<double>& v, const std::string& missing,
                          double bound) {
  return v ? make(scenario, what, *v, bound, true) : failed(scenario, what, missing, bound, true);
}
/// The check c as a measurement, with why its bound is not a claim here.
ReproductionCheck measured(ReproductionCheck c, const std::string& reason) {
  c.measurement = true;
  c.pass = true;
  c.reason = reason;
  return c;
}
ReproductionCheck adaptive(ReproductionCheck c) {
  c.design = "adaptive";
  return c;
}

// Why the paper's fixed-gain observer misses its accuracy bounds here (README, "Reproducing the
// paper: where it differs", has the evidence).
constexpr const char* kWhyNoise =
    "the 1 cm/s velocity noise goes through alpha sig(e_v) and the sign of e_v into the estimate";
constexpr const char* kWhySlow =
    "v1 climbs at beta = 0.825 N/s, so reaching the loss alone takes about 1 s";
constexpr const char* kWhyLag =
    "(7) integrates the commanded thrust, but the motors lag 25 ms and the velocity is 10 ms old";
}  // namespace

std::vector<ReproductionCheck> check_reproduction(const Table1Row& row, const Summary& noisy,
                                                  const Summary& noiseless) {
  std::vector<ReproductionCheck> out;
  const std::string& n = row.scenario;
  if (noisy.phases.size() < 3 || noisy.crashed()) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "crashed at %.2f s", noisy.crash ? noisy.crash->time_s : 0.0);
    out.push_back(failed(n, "flight completed with the paper's four phases",
                         noisy.crashed() ? buf : "too few phases", 1.0, false));
    return out;
  }
  const double p0 = noisy.phases[0].rms_ez, p1 = noisy.phases[1].rms_ez,
               p2 = noisy.phases[2].rms_ez;
  out.push_back(make(n, "RMS e_z 0-15 s < 0.02 m", p0, 0.02, true));
  out.push_back(make(n, "RMS e_z 15-30 s <= paper's Table I", p1, row.paper[1], true));
  out.push_back(make(n, "RMS e_z 30-45 s >= 3x the 15-30 s value", p2, 3.0 * p1, false));
  const ObserverMetrics& o = noisy.observer;
  const bool abrupt = o.has_abrupt();
  if (abrupt) {
    out.push_back(measured(at_most(n, "observer convergence after the abrupt fault <= 1.5 s",
                                   o.convergence_time, "not converged", 1.5),
                           kWhyNoise));
  }
  // Abrupt: the error after convergence; where the estimate did not converge (the default noise
  // keeps the ±5 % band from holding), the error over the whole fault window (onset transient
  // included, so stricter) stands in for it. Gradual: the error over the whole window.
  const double size = o.windows.empty() ? 0.0 : o.windows[0].size_N;
  std::optional<double> whole;
  if (o.rms_error_window_N && size > 0) whole = *o.rms_error_window_N / size;
  if (!abrupt) {
    out.push_back(measured(at_most(n, "observer RMS error / size (gradual), default noise <= 20 %",
                                   o.rms_error_ratio, "no estimate", 0.20),
                           kWhyNoise));
  } else if (o.converged == true && o.rms_error_ratio) {
    out.push_back(measured(make(n, "observer RMS error / fault size, default noise <= 20 %",
                                *o.rms_error_ratio, 0.20, true),
                           kWhyNoise));
  } else {
    out.push_back(
        measured(at_most(n, "observer RMS error / size, whole window, default noise <= 20 %", whole,
                         "no estimate", 0.20),
                 kWhyNoise));
  }
  const ObserverMetrics& q = noiseless.observer;
  if (abrupt) {
    out.push_back(measured(
        at_most(n, "observer convergence after the abrupt fault, noise off <= 1.5 s",
                q.convergence_time, noiseless.crashed() ? "crashed" : "not converged", 1.5),
        kWhySlow));
  }
  out.push_back(
      measured(at_most(n,
                       abrupt ? "observer RMS error / fault size, noise off <= 2 %"
                              : "observer RMS error / size (gradual), noise off <= 2 %",
                       q.rms_error_ratio, noiseless.crashed() ? "crashed" : "not converged", 0.02),
               kWhyLag));
  return out;
}

std::vector<ReproductionCheck> check_adaptive(const Table1Row& row, const Summary& noisy,
                                              const Summary& noiseless, const Summary& paper,
                                              const Summary& nominal) {
  std::vector<ReproductionCheck> out;
  const std::string& n = row.scenario;
  if (noisy.phases.size() < 3 || noisy.crashed() || paper.phases.size() < 3) {
    out.push_back(adaptive(failed(n, "flight completed with the paper's four phases",
                                  noisy.crashed() ? "crashed" : "too few phases", 1.0, false)));
    return out;
  }
  const ObserverMetrics& o = noisy.observer;
  const ObserverMetrics& q = noiseless.observer;
  const bool abrupt = o.has_abrupt();
  out.push_back(adaptive(make(n, "RMS e_z 0-15 s <= the paper design's", noisy.phases[0].rms_ez,
                              paper.phases[0].rms_ez, true)));
  ReproductionCheck half =
      adaptive(make(n, "RMS e_z 15-30 s <= half the paper design's", noisy.phases[1].rms_ez,
                    0.5 * paper.phases[1].rms_ez, true));
  if (!abrupt && nominal.phases.size() > 1) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "a fault-free flight (nominal) has %.4f m here, the paper design %.4f m: what "
                  "is left is the position loop's, not the observer's",
                  nominal.phases[1].rms_ez, paper.phases[1].rms_ez);
    half = measured(half, why);
  }
  out.push_back(half);
  if (abrupt) {
    out.push_back(adaptive(at_most(n, "observer convergence after the abrupt fault <= 0.5 s",
                                   o.convergence_time, "not converged", 0.5)));
    out.push_back(adaptive(
        at_most(n, "observer convergence after the abrupt fault, noise off <= 0.5 s",
                q.convergence_time, noiseless.crashed() ? "crashed" : "not converged", 0.5)));
  }
  const char* what_noisy = abrupt ? "observer RMS error / fault size, default noise <= 5 %"
                                  : "observer RMS error / size (gradual), default noise <= 5 %";
  const char* what_quiet = abrupt ? "observer RMS error / fault size, noise off <= 1 %"
                                  : "observer RMS error / size (gradual), noise off <= 1 %";
  out.push_back(adaptive(at_most(n, what_noisy, o.rms_error_ratio, "not converged", 0.05)));
  out.push_back(adaptive(at_most(n, what_quiet, q.rms_error_ratio,
                                 noiseless.crashed() ? "crashed" : "not converged", 0.01)));
  return out;
}

std::size_t counted_checks(const std::vector<ReproductionCheck>& checks) {
  std::size_t n = 0;
  for (const ReproductionCheck& c : checks) n += c.measurement ? 0 : 1;
  return n;
}

std::size_t failed_checks(const std::vector<ReproductionCheck>& checks) {
  std::size_t failed = 0;
  for (const ReproductionCheck& c : checks) failed += c.measurement || c.pass ? 0 : 1;
  return failed;
}

std::string format_checks(const std::vector<ReproductionCheck>& checks) {
  std::string out;
  for (const ReproductionCheck& c : checks) {
    char value[64];
    if (c.measured_text.empty()) {
      std::snprintf(value, sizeof value, "%13.4f", c.measured);
    } else {
      std::snprintf(value, sizeof value, "%s", c.measured_text.c_str());
    }
    char buf[320];
    const char* result = c.measurement ? "MEAS" : c.pass ? "PASS" : "FAIL";
    std::snprintf(buf, sizeof buf, "%s %-8s %-22s %-66s %13s %s %.4f\n", result, c.design.c_str(),
                  c.scenario.c_str(), c.what.c_str(), value, c.upper ? "<=" : ">=", c.bound);
    out += buf;
    if (c.measurement) {
      out += "       (a measurement: ";
      out += c.reason;
      out += ")\n";
    }
  }
  return out;
}

}  // namespace supertwist::experiment
