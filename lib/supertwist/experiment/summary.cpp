#include "supertwist/experiment/summary.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace supertwist::experiment {

namespace {

constexpr Scalar kWindow = 0.25;    // moving-average window [s]
constexpr Scalar kBand = 0.05;      // ±5 % of the fault's size

// Median of |f_loss| where the fault's profile is on its plateau (>= 99 % of its magnitude): the
// fault's size, robust to the thrust transients that make an effectiveness loss jitter.
Scalar fault_size(const std::vector<sim::LogRow>& rows, const fault::Profile& p) {
  std::vector<Scalar> v;
  for (const sim::LogRow& r : rows) {
    if (r.t >= p.t_start_s && r.t < p.t_end_s && std::abs(p.value(r.t)) >= 0.99 * std::abs(p.magnitude)) {
      v.push_back(std::abs(r.f_loss));
    }
  }
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// horizon: the end of the interval over which the estimate must stay in the band (the next event
// after the onset: the fault's removal begins, or the compensation is switched).
FaultWindowMetrics window_metrics(const std::vector<sim::LogRow>& rows, const fault::Profile& p, Scalar horizon,
                                  Scalar dt_log, Scalar observer_beta) {
  FaultWindowMetrics w;
  w.onset = p.t_start_s;
  w.end = p.t_end_s;
  w.size_N = fault_size(rows, p);
  if (w.size_N <= 0.0) return w;
  // A removal faster than beta [N/s] breaks Assumption 1 (|df_loss/dt| <= f̄1 < beta): no observer
  // of these gains can follow it, so the accuracy figure stops where such a removal begins.
  w.rms_end = (w.size_N / p.ramp_s > observer_beta) ? std::max(w.onset, w.end - p.ramp_s) : w.end;
  std::vector<std::size_t> idx;  // samples in [onset, horizon)
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].t >= w.onset && rows[i].t < horizon) idx.push_back(i);
  }
  if (idx.empty()) return w;
  // Trailing moving average of e_f = f_loss - f̂_loss over kWindow.
  const std::size_t n_avg = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kWindow / dt_log)));
  std::vector<Scalar> avg(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const std::size_t i = idx[k];
    const std::size_t first = i + 1 >= n_avg ? i + 1 - n_avg : 0;
    Scalar acc = 0.0;
    for (std::size_t j = first; j <= i; ++j) acc += rows[j].f_loss - rows[j].f_loss_hat;
    avg[k] = acc / static_cast<Scalar>(i - first + 1);
  }
  // The last sample outside the band decides: convergence means staying inside until the horizon.
  std::size_t from = 0;
  for (std::size_t k = idx.size(); k-- > 0;) {
    if (std::abs(avg[k]) > kBand * w.size_N) {
      from = k + 1;
      break;
    }
  }
  if (from >= idx.size()) return w;  // never settled before the horizon
  w.convergence_time = rows[idx[from]].t - w.onset;
  // RMS over the rest of the fault window (not only up to the horizon).
  Scalar sq = 0.0;
  std::size_t n = 0;
  for (const sim::LogRow& r : rows) {
    if (r.t >= w.onset + w.convergence_time && r.t < w.rms_end) {
      const Scalar e = r.f_loss - r.f_loss_hat;
      sq += e * e;
      ++n;
    }
  }
  w.rms_error_N = n ? std::sqrt(sq / static_cast<Scalar>(n)) : -1.0;
  return w;
}

}  // namespace

const char* to_string(FlightStatus s) noexcept {
  switch (s) {
    case FlightStatus::kCompleted: return "completed";
    case FlightStatus::kCrashed: return "crashed";
    case FlightStatus::kNotFlown: return "not_flown";
    case FlightStatus::kAborted: return "aborted";
  }
  return "completed";
}

Summary summarize(const Scenario& s, const sim::FlightLog& log) {
  Summary out;
  out.scenario = s.name;
  out.duration = s.config.duration_s;
  out.rows = log.rows.size();
  out.crashed = log.crashed;
  if (log.crashed) out.status = FlightStatus::kCrashed;
  out.crash_time = log.crash_time_s;
  out.crash_reason = log.crash_reason;
  const std::vector<sim::LogRow>& rows = log.rows;

  for (const Phase& ph : s.phases) {
    PhaseMetrics m;
    m.t0 = ph.t0;
    m.t1 = ph.t1;
    Scalar sz = 0.0, se = 0.0;
    for (const sim::LogRow& r : rows) {
      if (r.t < ph.t0 || r.t >= ph.t1) continue;
      sz += r.ez * r.ez;
      se += r.ex * r.ex + r.ey * r.ey + r.ez * r.ez;
      m.max_abs_ez = std::max(m.max_abs_ez, std::abs(r.ez));
      ++m.samples;
    }
    if (m.samples > 0) {
      m.rms_ez = std::sqrt(sz / static_cast<Scalar>(m.samples));
      m.rms_e = std::sqrt(se / static_cast<Scalar>(m.samples));
    }
    out.phases.push_back(m);
  }

  // Fault windows: the paper's uniform fault and each per-motor fault.
  const Scalar dt_log = static_cast<Scalar>(s.config.log_decimation) / s.config.sim.rates.controller_hz;
  std::vector<const fault::Profile*> profiles;
  // A controller without a thrust-loss estimate (cascaded-pid) has no observer figures.
  const bool has_observer = s.config.controller_kind != control::ControllerKind::kCascadedPid;
  if (has_observer && s.config.fault.type != fault::FaultType::kNone && s.config.fault.profile.magnitude != 0.0) {
    profiles.push_back(&s.config.fault.profile);
  }
  for (const fault::Profile& p : s.config.motor_faults.dk) {
    if (has_observer && p.magnitude != 0.0) profiles.push_back(&p);
  }
  ObserverMetrics& om = out.observer;
  Scalar sq = 0.0, n = 0.0, size = 0.0;
  om.converged = !profiles.empty();
  const fault::CompensationWindow& comp = s.config.compensation;
  for (const fault::Profile* p : profiles) {
    Scalar horizon = std::max(p->t_start_s, p->t_end_s - p->ramp_s);  // removal begins
    for (Scalar switch_t : {comp.t_on_s, comp.t_off_s}) {
      if (switch_t > p->t_start_s && switch_t < horizon) horizon = switch_t;
    }
    const FaultWindowMetrics w = window_metrics(rows, *p, horizon, dt_log, s.config.controller.observer.beta);
    size = std::max(size, w.size_N);
    if (w.convergence_time < 0) {
      om.converged = false;
    } else {
      om.convergence_time = std::max(om.convergence_time, w.convergence_time);
      for (const sim::LogRow& r : rows) {
        if (r.t >= w.onset + w.convergence_time && r.t < w.rms_end) {
          const Scalar e = r.f_loss - r.f_loss_hat;
          sq += e * e;
          n += 1.0;
        }
      }
    }
    om.windows.push_back(w);
  }
  if (om.converged && n > 0) {
    om.rms_error_N = std::sqrt(sq / n);
    om.rms_error_ratio = size > 0 ? om.rms_error_N / size : -1.0;
  } else {
    om.convergence_time = -1.0;
  }
  // Also the error over the whole window, defined whether or not the estimate converged.
  Scalar sq_all = 0.0, n_all = 0.0;
  for (const fault::Profile* p : profiles) {
    for (const sim::LogRow& r : rows) {
      if (r.t >= p->t_start_s && r.t < p->t_end_s) {
        const Scalar e = r.f_loss - r.f_loss_hat;
        sq_all += e * e;
        n_all += 1.0;
      }
    }
  }
  if (n_all > 0 && size > 0) {
    om.rms_error_window_N = std::sqrt(sq_all / n_all);
  }
  return out;
}

std::string summary_json(const Summary& s, bool with_timing) {
  using nlohmann::ordered_json;
  auto opt = [](Scalar v) { return v < 0 ? ordered_json(nullptr) : ordered_json(v); };
  ordered_json j;
  j["scenario"] = s.scenario;
  j["status"] = to_string(s.status);
  j["complete"] = s.status == FlightStatus::kCompleted;
  j["failure"] = s.failure.empty() ? ordered_json(nullptr) : ordered_json(s.failure);
  j["duration"] = s.duration;
  j["rows"] = s.rows;
  j["crashed"] = s.crashed;
  j["crash_time"] = s.crashed ? ordered_json(s.crash_time) : ordered_json(nullptr);
  j["crash_reason"] = s.crashed ? ordered_json(s.crash_reason) : ordered_json(nullptr);
  ordered_json phases = ordered_json::array();
  for (const PhaseMetrics& p : s.phases) {
    ordered_json o;
    o["t0"] = p.t0;
    o["t1"] = p.t1;
    // A phase with no samples has no errors (not a perfect score of 0).
    const bool flown = p.samples > 0;
    o["rms_ez"] = flown ? ordered_json(p.rms_ez) : ordered_json(nullptr);
    o["rms_e"] = flown ? ordered_json(p.rms_e) : ordered_json(nullptr);
    o["max_abs_ez"] = flown ? ordered_json(p.max_abs_ez) : ordered_json(nullptr);
    o["samples"] = p.samples;
    phases.push_back(o);
  }
  j["phases"] = phases;
  ordered_json obs;
  obs["rms_error"] = opt(s.observer.rms_error_N);
  obs["convergence_time"] = opt(s.observer.convergence_time);
  obs["rms_error_ratio"] = opt(s.observer.rms_error_ratio);
  obs["rms_error_whole_window"] = opt(s.observer.rms_error_window_N);
  ordered_json wins = ordered_json::array();
  for (const FaultWindowMetrics& w : s.observer.windows) {
    ordered_json o;
    o["onset"] = w.onset;
    o["end"] = w.end;
    o["accuracy_end"] = w.rms_end;
    o["fault_size"] = w.size_N;
    o["convergence_time"] = opt(w.convergence_time);
    o["rms_error"] = opt(w.rms_error_N);
    wins.push_back(o);
  }
  obs["faults"] = wins;
  j["observer"] = obs;
  if (with_timing) {
    ordered_json t;
    t["wall_time_s"] = s.wall_time_s;
    t["real_time_factor"] = s.real_time_factor;
    j["timing"] = t;
  }
  return j.dump(2) + "\n";
}

}  // namespace supertwist::experiment
