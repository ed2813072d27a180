#include "supertwist/experiment/reproduction.hpp"

#include <cstdio>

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
ReproductionCheck make(const std::string& scenario, const std::string& what, double measured, double bound,
                       bool upper) {
  ReproductionCheck c{scenario, what, measured, bound, upper, false};
  c.pass = upper ? measured <= bound : measured >= bound;
  return c;
}
}  // namespace

std::vector<ReproductionCheck> check_reproduction(const Table1Row& row, bool abrupt, const Summary& noisy,
                                                  const Summary& noiseless) {
  std::vector<ReproductionCheck> out;
  const std::string& n = row.scenario;
  if (noisy.phases.size() < 3 || noisy.crashed) {
    out.push_back(make(n, "flight completed with the paper's four phases", 0.0, 1.0, false));
    return out;
  }
  const double p0 = noisy.phases[0].rms_ez, p1 = noisy.phases[1].rms_ez, p2 = noisy.phases[2].rms_ez;
  out.push_back(make(n, "RMS e_z 0-15 s < 0.02 m", p0, 0.02, true));
  out.push_back(make(n, "RMS e_z 15-30 s <= paper's Table I", p1, row.paper[1], true));
  out.push_back(make(n, "RMS e_z 30-45 s >= 3x the 15-30 s value", p2, 3.0 * p1, false));
  const ObserverMetrics& o = noisy.observer;
  if (abrupt) {
    out.push_back(make(n, "observer convergence after the abrupt fault <= 1.5 s",
                       o.convergence_time < 0 ? 1e9 : o.convergence_time, 1.5, true));
  }
  // With noise the strict ±5 % convergence may never be reached; then the error over the whole
  // fault window (onset transient included, so stricter) stands in for "after convergence".
  const double size = o.windows.empty() ? 0.0 : o.windows[0].size_N;
  const double whole = (o.rms_error_window_N >= 0 && size > 0) ? o.rms_error_window_N / size : 1e9;
  const bool strict = o.converged && o.convergence_time <= 1.5;
  out.push_back(make(n, strict ? "observer RMS error / fault size, default noise <= 20 %"
                               : "observer RMS error / size, whole window, default noise <= 20 %",
                     strict ? o.rms_error_ratio : whole, 0.20, true));
  if (abrupt) {
    const double c = noiseless.observer.convergence_time;
    out.push_back(make(n, "observer convergence after the abrupt fault, noise off <= 1.5 s", c < 0 ? 1e9 : c, 1.5, true));
  }
  const double q = noiseless.observer.rms_error_ratio;
  out.push_back(make(n, "observer RMS error / fault size, noise off <= 2 %", q < 0 ? 1e9 : q, 0.02, true));
  return out;
}

std::string format_checks(const std::vector<ReproductionCheck>& checks) {
  std::string out;
  for (const ReproductionCheck& c : checks) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s %-22s %-64s %8.4f %s %.4f\n", c.pass ? "PASS" : "FAIL", c.scenario.c_str(),
                  c.what.c_str(), c.measured, c.upper ? "<=" : ">=", c.bound);
    out += buf;
  }
  return out;
}

}  // namespace supertwist::experiment
