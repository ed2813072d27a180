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

namespace {
ReproductionCheck make(const std::string& scenario, const std::string& what, double measured,
                       double bound, bool upper) {
  ReproductionCheck c{scenario, what, measured, {}, bound, upper, false};
  c.pass = upper ? measured <= bound : measured >= bound;
  return c;
}
/// A check whose measurement is not a number: it fails, and says what happened.
ReproductionCheck failed(const std::string& scenario, const std::string& what,
                         const std::string& text, double bound, bool upper) {
  return ReproductionCheck{scenario, what, 0.0, text, bound, upper, false};
}
ReproductionCheck at_most(const std::string& scenario, const std::string& what,
                          const std::optional<double>& v, const std::string& missing,
                          double bound) {
  return v ? make(scenario, what, *v, bound, true) : failed(scenario, what, missing, bound, true);
}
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
    out.push_back(at_most(n, "observer convergence after the abrupt fault <= 1.5 s",
                          o.convergence_time, "not converged", 1.5));
  }
  // Abrupt: the error after convergence; where the estimate did not converge (the default noise
  // keeps the ±5 % band from holding), the error over the whole fault window (onset transient
  // included, so stricter) stands in for it. Gradual: the error over the whole window.
  const double size = o.windows.empty() ? 0.0 : o.windows[0].size_N;
  std::optional<double> whole;
  if (o.rms_error_window_N && size > 0) whole = *o.rms_error_window_N / size;
  if (!abrupt) {
    out.push_back(at_most(n, "observer RMS error / size (gradual), default noise <= 20 %",
                          o.rms_error_ratio, "no estimate", 0.20));
  } else if (o.converged == true && o.rms_error_ratio) {
    out.push_back(make(n, "observer RMS error / fault size, default noise <= 20 %",
                       *o.rms_error_ratio, 0.20, true));
  } else {
    out.push_back(at_most(n, "observer RMS error / size, whole window, default noise <= 20 %",
                          whole, "no estimate", 0.20));
  }
  const ObserverMetrics& q = noiseless.observer;
  if (abrupt) {
    out.push_back(at_most(n, "observer convergence after the abrupt fault, noise off <= 1.5 s",
                          q.convergence_time, noiseless.crashed() ? "crashed" : "not converged",
                          1.5));
  }
  out.push_back(at_most(n,
                        abrupt ? "observer RMS error / fault size, noise off <= 2 %"
                               : "observer RMS error / size (gradual), noise off <= 2 %",
                        q.rms_error_ratio, noiseless.crashed() ? "crashed" : "not converged",
                        0.02));
  return out;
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
    std::snprintf(buf, sizeof buf, "%s %-22s %-66s %13s %s %.4f\n", c.pass ? "PASS" : "FAIL",
                  c.scenario.c_str(), c.what.c_str(), value, c.upper ? "<=" : ">=", c.bound);
    out += buf;
  }
  return out;
}

}  // namespace supertwist::experiment
