#include "supertwist/experiment/summary.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace supertwist::experiment {

namespace {

constexpr Scalar kWindow = 0.25;  // moving-average window [s]
constexpr Scalar kBand = 0.05;    // ±5 % of the fault's size

// Median of |f_loss| where the fault's profile is on its plateau (>= 99 % of its magnitude): the
// fault's size, robust to the thrust transients that make an effectiveness loss jitter.
Scalar fault_size(const std::vector<record::LogRow>& rows, const fault::Profile& p) {
  std::vector<Scalar> v;
  for (const record::LogRow& r : rows) {
    if (r.t >= p.t_start_s && r.t < p.t_end_s &&
        std::abs(p.value(r.t)) >= 0.99 * std::abs(p.magnitude)) {
      v.push_back(std::abs(r.f_loss));
    }
  }
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The fault's size as planned, for telling abrupt from gradual when the plateau was never reached
// (a crash during the onset): an additive loss is M a, an effectiveness loss Δk of the hover
// thrust.
Scalar planned_size(const Scenario& s, const fault::Profile& p, bool uniform) {
  const sim::VehicleParams& v = s.config.sim.vehicle;
  const Scalar weight = v.mass_kg * v.gravity;
  if (!uniform) return std::abs(p.magnitude) * weight / 4.0;
  if (s.config.fault.type == fault::FaultType::kAdditive) return std::abs(p.magnitude) * v.mass_kg;
  return std::abs(p.magnitude) * weight;
}

// RMS of f_loss - f̂_loss over the rows with from <= t < to, accumulated into sq / n.
void accumulate(const std::vector<record::LogRow>& rows, Scalar from, Scalar to, Scalar& sq,
                std::size_t& n) {
  for (const record::LogRow& r : rows) {
    if (r.t >= from && r.t < to) {
      const Scalar e = r.f_loss - r.f_loss_hat;
      sq += e * e;
      ++n;
    }
  }
}

// horizon: the end of the interval over which an abrupt window's estimate must stay in the band
// (the next event after the onset: the fault's removal begins, or the compensation is switched).
FaultWindowMetrics window_metrics(const std::vector<record::LogRow>& rows, const fault::Profile& p,
                                  Scalar horizon, Scalar dt_log, Scalar observer_beta,
                                  Scalar planned) {
  FaultWindowMetrics w;
  w.onset = p.t_start_s;
  w.end = p.t_end_s;
  w.ramp = p.ramp_s;
  w.horizon = horizon;
  w.size_N = fault_size(rows, p);
  const Scalar size_for_kind = w.size_N > 0.0 ? w.size_N : planned;
  // An onset faster than beta [N/s] breaks Assumption 1 (|df_loss/dt| <= f̄1 < beta) while it lasts.
  w.onset_kind =
      size_for_kind / p.ramp_s > observer_beta ? OnsetKind::kAbrupt : OnsetKind::kGradual;
  // So does a removal that fast: the accuracy figure stops where such a removal begins.
  w.rms_end =
      (size_for_kind / p.ramp_s > observer_beta) ? std::max(w.onset, w.end - p.ramp_s) : w.end;
  if (w.size_N <= 0.0) return w;
  if (w.onset_kind == OnsetKind::kGradual) {
    // Tracked from the start: no convergence time; the error over the whole accuracy interval.
    Scalar sq = 0.0;
    std::size_t n = 0;
    accumulate(rows, w.onset, w.rms_end, sq, n);
    if (n > 0) w.rms_error_N = std::sqrt(sq / static_cast<Scalar>(n));
    return w;
  }
  std::vector<std::size_t> idx;  // samples in [onset, horizon)
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].t >= w.onset && rows[i].t < horizon) idx.push_back(i);
  }
  if (idx.empty()) return w;
  // Trailing moving average of e_f = f_loss - f̂_loss over kWindow.
  const std::size_t n_avg =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kWindow / dt_log)));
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
  const Scalar t_c = rows[idx[from]].t;
  if (!held_long_enough(t_c - w.onset, horizon - t_c)) return w;  // held only for a moment
  // A flight that ended (crashed) before the horizon has not shown that the band holds up to it.
  if (rows.back().t < horizon - dt_log * 1.5) return w;
  w.convergence_time = t_c - w.onset;
  // RMS over the rest of the fault window (not only up to the horizon).
  Scalar sq = 0.0;
  std::size_t n = 0;
  accumulate(rows, t_c, w.rms_end, sq, n);
  if (n > 0) w.rms_error_N = std::sqrt(sq / static_cast<Scalar>(n));
  return w;
}

}  // namespace

const char* to_string(FlightStatus s) noexcept {
  switch (s) {
    case FlightStatus::kCompleted:
      return "completed";
    case FlightStatus::kCrashed:
      return "crashed";
    case FlightStatus::kNotFlown:
      return "not_flown";
    case FlightStatus::kAborted:
      return "aborted";
  }
  return "completed";
}

const char* to_string(OnsetKind k) noexcept {
  return k == OnsetKind::kGradual ? "gradual" : "abrupt";
}

Summary summarize(const Scenario& s, const record::FlightLog& log) {
  Summary out;
  out.scenario = s.name;
  out.duration = s.config.duration_s;
  out.rows = log.rows.size();
  if (log.crashed) {
    out.status = FlightStatus::kCrashed;
    out.crash = CrashInfo{log.crash_time_s, log.crash_reason, log.crash_z_m, log.crash_vz_mps};
  }
  const std::vector<record::LogRow>& rows = log.rows;

  for (const Phase& ph : s.phases) {
    PhaseMetrics m;
    m.t0 = ph.t0;
    m.t1 = ph.t1;
    Scalar sz = 0.0, se = 0.0;
    for (const record::LogRow& r : rows) {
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
  const Scalar dt_log =
      static_cast<Scalar>(s.config.log_decimation) / s.config.sim.rates.controller_hz;
  std::vector<std::pair<const fault::Profile*, bool>> profiles;  // (profile, uniform)
  // A controller without a thrust-loss estimate (cascaded-pid) has no observer figures.
  const bool has_observer = s.config.controller_kind != control::ControllerKind::kCascadedPid;
  if (has_observer && s.config.fault.type != fault::FaultType::kNone &&
      s.config.fault.profile.magnitude != 0.0) {
    profiles.emplace_back(&s.config.fault.profile, true);
  }
  for (const fault::Profile& p : s.config.motor_faults.dk) {
    if (has_observer && p.magnitude != 0.0) profiles.emplace_back(&p, false);
  }
  ObserverMetrics& om = out.observer;
  Scalar sq = 0.0, size = 0.0;
  std::size_t n = 0;
  bool all_accurate = !profiles.empty();
  const fault::CompensationWindow& comp = s.config.compensation;
  for (const auto& [p, uniform] : profiles) {
    Scalar horizon = std::max(p->t_start_s, p->t_end_s - p->ramp_s);  // removal begins
    for (Scalar switch_t : {comp.t_on_s, comp.t_off_s}) {
      if (switch_t > p->t_start_s && switch_t < horizon) horizon = switch_t;
    }
    const FaultWindowMetrics w = window_metrics(
        rows, *p, horizon, dt_log, s.config.controller.observer.beta, planned_size(s, *p, uniform));
    size = std::max(size, w.size_N);
    if (w.onset_kind == OnsetKind::kAbrupt) {
      if (!om.converged.has_value()) om.converged = true;
      if (!w.convergence_time) {
        om.converged = false;
      } else {
        om.convergence_time = std::max(om.convergence_time.value_or(0.0), *w.convergence_time);
      }
    }
    if (w.rms_error_N) {
      accumulate(rows, w.convergence_time ? w.onset + *w.convergence_time : w.onset, w.rms_end, sq,
                 n);
    } else {
      all_accurate = false;
    }
    om.windows.push_back(w);
  }
  if (om.converged == false) om.convergence_time.reset();
  if (all_accurate && n > 0) {
    om.rms_error_N = std::sqrt(sq / static_cast<Scalar>(n));
    if (size > 0) om.rms_error_ratio = *om.rms_error_N / size;
  }
  // Also the error over the whole window, defined whether or not the estimate converged.
  Scalar sq_all = 0.0;
  std::size_t n_all = 0;
  for (const auto& pu : profiles)
    accumulate(rows, pu.first->t_start_s, pu.first->t_end_s, sq_all, n_all);
  if (n_all > 0 && size > 0) om.rms_error_window_N = std::sqrt(sq_all / static_cast<Scalar>(n_all));
  return out;
}

std::string summary_json(const Summary& s, bool with_timing) {
  using nlohmann::ordered_json;
  auto opt = [](const auto& v) { return v ? ordered_json(*v) : ordered_json(nullptr); };
  auto num = [](Scalar v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  ordered_json j;
  j["scenario"] = s.scenario;
  j["status"] = to_string(s.status);
  j["complete"] = s.status == FlightStatus::kCompleted;
  j["failure"] = s.failure.empty() ? ordered_json(nullptr) : ordered_json(s.failure);
  j["duration"] = s.duration;
  j["rows"] = s.rows;
  j["crashed"] = s.crashed();
  if (s.crash) {
    ordered_json c;
    c["time"] = s.crash->time_s;
    c["reason"] = s.crash->reason;
    c["z"] = num(s.crash->z_m);
    c["vz"] = num(s.crash->vz_mps);
    j["crash"] = c;
  } else {
    j["crash"] = nullptr;
  }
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
  obs["converged"] = opt(s.observer.converged);
  ordered_json wins = ordered_json::array();
  for (const FaultWindowMetrics& w : s.observer.windows) {
    ordered_json o;
    o["start"] = w.onset;
    o["end"] = w.end;
    o["onset"] = to_string(w.onset_kind);
    o["ramp"] = w.ramp;
    o["horizon"] = w.horizon;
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
