#include "supertwist/experiment/summary.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace supertwist::experiment {

namespace {

constexpr Scalar kWindow = 0.25;  // moving-average window [s]
constexpr Scalar kBand = 0.05;    // ±5 % of the fault's size
// Reserved up front per fault window [values]; a longer window grows as it flies.
constexpr std::size_t kMaxReserved = std::size_t{1} << 20;

// Median of the |f_loss| values on the fault profile's plateau: the fault's size.
Scalar median(std::vector<Scalar> v) {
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

}  // namespace

// Sum of squares of the estimate error over the steps with from <= t < to, in step order,
// accumulated into sq / n.
void SummaryBuilder::Window::accumulate(Scalar from, Scalar to, Scalar& sq, std::size_t& n) const {
  for (const Step& r : steps) {
    if (r.t >= from && r.t < to) {
      sq += r.e * r.e;
      ++n;
    }
  }
}

SummaryBuilder::SummaryBuilder(const Scenario& s)
    : s_(&s),
      dt_(1.0 / s.config.sim.rates.controller_hz),
      n_avg_(std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kWindow / dt_)))),
      recent_(n_avg_ - 1) {
  for (const Phase& ph : s.phases) phases_.emplace_back(ph.t0, ph.t1);
  // Fault windows: the paper's uniform fault and each per-motor fault. A controller without a
  // thrust-loss estimate (cascaded-pid) has no observer figures.
  const bool has_observer = s.config.controller_kind != control::ControllerKind::kCascadedPid;
  const fault::CompensationWindow& comp = s.config.compensation;
  auto add_window = [&](const fault::Profile& p, bool uniform) {
    Window w;
    w.profile = &p;
    w.planned = planned_size(s, p, uniform);
    // horizon: the end of the interval over which an abrupt window's estimate must stay in the
    // band (the next event after the onset: the fault's removal begins, or the compensation is
    // switched).
    w.horizon = std::max(p.t_start_s, p.t_end_s - p.ramp_s);
    for (Scalar switch_t : {comp.t_on_s, comp.t_off_s}) {
      if (switch_t > p.t_start_s && switch_t < w.horizon) w.horizon = switch_t;
    }
    const Scalar n_steps =
        std::ceil((std::min(p.t_end_s, s.config.duration_s) - p.t_start_s) / dt_) +
        static_cast<Scalar>(n_avg_) + 2.0;
    const auto reserve =
        static_cast<std::size_t>(std::clamp(n_steps, 0.0, static_cast<Scalar>(kMaxReserved)));
    w.steps.reserve(reserve);
    w.plateau.reserve(reserve);
    windows_.push_back(std::move(w));
  };
  // The height error after each fault's onset and removal, whatever the controller.
  auto add_response = [&](const fault::Profile& p) {
    Response r;
    r.onset = p.t_start_s;
    r.has_removal = p.t_end_s < s.config.duration_s;
    r.removal = std::max(p.t_start_s, p.t_end_s - p.ramp_s);
    responses_.push_back(r);
  };
  if (s.config.fault.type != fault::FaultType::kNone && s.config.fault.profile.magnitude != 0.0) {
    if (has_observer) add_window(s.config.fault.profile, true);
    add_response(s.config.fault.profile);
  }
  for (const fault::Profile& p : s.config.motor_faults.dk) {
    if (p.magnitude == 0.0) continue;
    if (has_observer) add_window(p, false);
    add_response(p);
  }
}

void SummaryBuilder::on_row(const record::LogRow& r) noexcept {
  if (r.t < 0.0) return;  // a hover calibration's row (fly logs them): not the mission's
  ++steps_;
  last_t_ = r.t;
  for (PhaseAcc& a : phases_) {
    if (r.t < a.m.t0 || r.t >= a.m.t1) continue;
    a.sz += r.ez * r.ez;
    a.se += r.ex * r.ex + r.ey * r.ey + r.ez * r.ez;
    a.m.max_abs_ez = std::max(a.m.max_abs_ez, std::abs(r.ez));
    ++a.m.samples;
  }
  max_abs_e_ = std::max(max_abs_e_, std::sqrt(r.ex * r.ex + r.ey * r.ey + r.ez * r.ez));
  for (Response& a : responses_) {
    if (r.t >= a.onset && r.t < a.onset + kResponseWindow)
      a.max_onset = std::max(a.max_onset, std::abs(r.ez));
    if (a.has_removal && r.t >= a.removal && r.t < a.removal + kResponseWindow)
      a.max_removal = std::max(a.max_removal, std::abs(r.ez));
  }
  const Step step{r.t, r.f_loss - r.f_loss_hat};
  try {
    for (Window& w : windows_) {
      const fault::Profile& p = *w.profile;
      if (r.t < p.t_start_s || r.t >= p.t_end_s) continue;
      if (w.steps.empty()) {  // the trailing mean at the onset reaches back before it
        for (std::size_t k = 0; k < recent_count_; ++k) {
          w.steps.push_back(
              recent_[(recent_next_ + recent_.size() - recent_count_ + k) % recent_.size()]);
        }
      }
      w.steps.push_back(step);
      if (std::abs(p.value(r.t)) >= 0.99 * std::abs(p.magnitude)) {
        w.plateau.push_back(std::abs(r.f_loss));
      }
    }
  } catch (...) {  // std::bad_alloc: reported by finish()
    out_of_memory_ = true;
  }
  if (!recent_.empty()) {
    recent_[recent_next_] = step;
    recent_next_ = (recent_next_ + 1) % recent_.size();
    recent_count_ = std::min(recent_count_ + 1, recent_.size());
  }
}

FaultWindowMetrics SummaryBuilder::window_metrics(const Window& win) const {
  const fault::Profile& p = *win.profile;
  const std::vector<Step>& rows = win.steps;
  FaultWindowMetrics w;
  w.onset = p.t_start_s;
  w.end = p.t_end_s;
  w.ramp = p.ramp_s;
  w.horizon = win.horizon;
  // The median of |f_loss| where the profile is on its plateau (>= 99 % of its magnitude): the
  // fault's size, robust to the thrust transients that make an effectiveness loss jitter.
  w.size_N = median(win.plateau);
  const Scalar size_for_kind = w.size_N > 0.0 ? w.size_N : win.planned;
  const Scalar beta = s_->config.controller.observer.beta;
  // An onset faster than beta [N/s] breaks Assumption 1 (|df_loss/dt| <= f̄1 < beta) while it lasts.
  w.onset_kind = size_for_kind / p.ramp_s > beta ? OnsetKind::kAbrupt : OnsetKind::kGradual;
  // So does a removal that fast: the accuracy figure stops where such a removal begins.
  w.rms_end = (size_for_kind / p.ramp_s > beta) ? std::max(w.onset, w.end - p.ramp_s) : w.end;
  if (w.size_N <= 0.0) return w;
  if (w.onset_kind == OnsetKind::kGradual) {
    // Tracked from the start: no convergence time; the error over the whole accuracy interval.
    Scalar sq = 0.0;
    std::size_t n = 0;
    win.accumulate(w.onset, w.rms_end, sq, n);
    if (n > 0) w.rms_error_N = std::sqrt(sq / static_cast<Scalar>(n));
    return w;
  }
  const Scalar horizon = win.horizon;
  std::vector<std::size_t> idx;  // steps in [onset, horizon)
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].t >= w.onset && rows[i].t < horizon) idx.push_back(i);
  }
  if (idx.empty()) return w;
  // Trailing moving average of e_f = f_loss - f̂_loss over kWindow.
  std::vector<Scalar> avg(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const std::size_t i = idx[k];
    const std::size_t first = i + 1 >= n_avg_ ? i + 1 - n_avg_ : 0;
    Scalar acc = 0.0;
    for (std::size_t j = first; j <= i; ++j) acc += rows[j].e;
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
  if (last_t_ < horizon - dt_ * 1.5) return w;
  w.convergence_time = t_c - w.onset;
  // RMS over the rest of the fault window (not only up to the horizon).
  Scalar sq = 0.0;
  std::size_t n = 0;
  win.accumulate(t_c, w.rms_end, sq, n);
  if (n > 0) w.rms_error_N = std::sqrt(sq / static_cast<Scalar>(n));
  return w;
}

Summary SummaryBuilder::finish(const record::FlightLog& flight, std::size_t logged_rows) const {
  if (out_of_memory_)
    throw std::runtime_error(s_->name + ": out of memory for the observer metrics");
  Summary out;
  out.scenario = s_->name;
  out.duration = s_->config.duration_s;
  out.rows = logged_rows;
  out.steps = steps_;
  out.max_abs_e = max_abs_e_;
  if (flight.crashed) {
    out.status = FlightStatus::kCrashed;
    out.crash = CrashInfo{flight.crash_time_s, flight.crash_reason, flight.crash_z_m,
                          flight.crash_vz_mps, std::nullopt,        std::nullopt};
    if (std::isfinite(flight.touchdown_speed_mps)) {
      out.crash->impact_speed_mps = flight.touchdown_speed_mps;
      out.crash->impact_tilt_rad = flight.touchdown_tilt_rad;
    }
  } else if (flight.landed) {
    out.status = FlightStatus::kLanded;
    out.landing =
        LandingInfo{flight.touchdown_time_s, flight.touchdown_speed_mps, flight.touchdown_tilt_rad};
  }
  if (flight.monitored) {
    FailsafeReport f;
    f.enabled = flight.failsafe_enabled;
    if (std::isfinite(flight.failsafe_time_s)) {
      f.triggered_s = flight.failsafe_time_s;
      f.reason = flight.failsafe_reason;
      if (std::isfinite(flight.touchdown_speed_mps) &&
          flight.touchdown_time_s >= flight.failsafe_time_s) {
        f.touchdown_speed_mps = flight.touchdown_speed_mps;
      }
    }
    out.failsafe = f;
  }
  if (flight.monitored && flight.alarm_enabled) {
    AlarmReport a;
    a.detections = flight.alarm_detections;
    a.events = flight.alarm_events;
    a.false_alarms = flight.alarm_false_alarms;
    if (!flight.alarm_events.empty()) a.first_detection_s = flight.alarm_events.front().time_s;
    out.alarm = a;
  }
  for (const PhaseAcc& a : phases_) {
    PhaseMetrics m = a.m;
    if (m.samples > 0) {
      m.rms_ez = std::sqrt(a.sz / static_cast<Scalar>(m.samples));
      m.rms_e = std::sqrt(a.se / static_cast<Scalar>(m.samples));
    }
    out.phases.push_back(m);
  }

  ObserverMetrics& om = out.observer;
  Scalar sq = 0.0, size = 0.0;
  std::size_t n = 0;
  bool all_accurate = !windows_.empty();
  for (const Window& win : windows_) {
    const FaultWindowMetrics w = window_metrics(win);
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
      win.accumulate(w.convergence_time ? w.onset + *w.convergence_time : w.onset, w.rms_end, sq,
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
  for (const Window& win : windows_)
    win.accumulate(win.profile->t_start_s, win.profile->t_end_s, sq_all, n_all);
  if (n_all > 0 && size > 0) om.rms_error_window_N = std::sqrt(sq_all / static_cast<Scalar>(n_all));
  // A 5 s interval counts only when the flight lasted to its end (the last step is one period
  // before it) and the scenario is that long.
  auto flown_to = [&](Scalar t1) {
    return t1 <= s_->config.duration_s + 1e-9 && steps_ > 0 && last_t_ >= t1 - dt_ * 1.5;
  };
  for (const Response& a : responses_) {
    FaultResponseMetrics m;
    m.onset = a.onset;
    if (flown_to(a.onset + kResponseWindow)) m.max_abs_ez_after_onset = a.max_onset;
    if (a.has_removal) {
      m.removal = a.removal;
      if (flown_to(a.removal + kResponseWindow)) m.max_abs_ez_after_removal = a.max_removal;
    }
    out.fault_response.push_back(m);
  }
  if (out.alarm && !om.windows.empty()) {
    Scalar onset = om.windows.front().onset;
    for (const FaultWindowMetrics& w : om.windows) onset = std::min(onset, w.onset);
    for (const record::AlarmEvent& e : out.alarm->events) {
      if (!e.false_alarm && e.time_s >= onset) {
        out.alarm->detection_delay_s = e.time_s - onset;
        break;
      }
    }
  }
  return out;
}

Summary summarize(const Scenario& s, const record::FlightLog& log) {
  SummaryBuilder b(s);
  for (const record::LogRow& r : log.rows) b.on_row(r);
  return b.finish(log, log.rows.size());
}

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
    case FlightStatus::kLanded:
      return "landed";
  }
  return "completed";
}

const char* to_string(OnsetKind k) noexcept {
  return k == OnsetKind::kGradual ? "gradual" : "abrupt";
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
    c["impact_speed"] = opt(s.crash->impact_speed_mps);
    c["tilt_deg"] = s.crash->impact_tilt_rad ? ordered_json(*s.crash->impact_tilt_rad * 180.0 / kPi)
                                             : ordered_json(nullptr);
    j["crash"] = c;
  } else {
    j["crash"] = nullptr;
  }
  if (s.landing) {
    ordered_json l;
    l["time"] = s.landing->time_s;
    l["speed"] = s.landing->speed_mps;
    l["tilt_deg"] = s.landing->tilt_rad * 180.0 / kPi;
    j["landing"] = l;
  } else {
    j["landing"] = nullptr;
  }
  if (s.alarm) {
    ordered_json a;
    a["first_detection_s"] = opt(s.alarm->first_detection_s);
    a["detection_delay_s"] = opt(s.alarm->detection_delay_s);
    a["false_alarms"] = s.alarm->false_alarms;
    a["detection_count"] = s.alarm->detections;
    ordered_json list = ordered_json::array();
    for (const record::AlarmEvent& e : s.alarm->events) {
      ordered_json o;
      o["time"] = e.time_s;
      o["size"] = e.size;
      o["false_alarm"] = e.false_alarm;
      o["cleared"] = num(e.cleared_s);
      list.push_back(o);
    }
    a["detections"] = list;
    j["alarm"] = a;
  } else {
    j["alarm"] = nullptr;
  }
  if (s.failsafe) {
    ordered_json f;
    f["enabled"] = s.failsafe->enabled;
    f["triggered_s"] = opt(s.failsafe->triggered_s);
    f["reason"] =
        s.failsafe->reason.empty() ? ordered_json(nullptr) : ordered_json(s.failsafe->reason);
    f["touchdown_speed"] = opt(s.failsafe->touchdown_speed_mps);
    j["failsafe"] = f;
  } else {
    j["failsafe"] = nullptr;
  }
  if (s.battery) {  // absent without a battery
    ordered_json b;
    b["charge_start"] = s.battery->charge_start;
    b["charge_end"] = s.battery->charge_end;
    b["used_mAh"] = s.battery->used_mAh;
    b["voltage_end"] = s.battery->voltage_end;
    b["thrust_ratio_end"] = s.battery->thrust_ratio_end;
    b["px4_scale_end"] = s.battery->px4_scale_end;
    j["battery"] = b;
  }
  if (s.calibration) {  // absent when thrust.calibrate_hover is 0
    const control::HoverCalibrationResult& c = *s.calibration;
    ordered_json o;
    o["hover_thrust"] = num(c.hover_thrust);
    o["configured"] = c.configured;
    o["seconds"] = c.seconds;
    o["accepted"] = c.accepted;
    o["deviation"] = num(c.deviation);
    o["drift"] = num(c.drift);
    o["samples"] = c.samples;
    o["max_deviation"] = control::kMaxHoverDeviation;
    o["max_drift"] = control::kMaxHoverDrift;
    o["reason"] = c.accepted ? ordered_json(nullptr) : ordered_json(control::refusal_text(c));
    // After acceptance: the hold at trajectory(0) until the altitude settled, before t = 0.
    o["settle_seconds"] = c.accepted ? ordered_json(c.settle_seconds) : ordered_json(nullptr);
    o["settled"] = c.accepted ? ordered_json(c.settled) : ordered_json(nullptr);
    j["calibration"] = o;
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
  ordered_json resp = ordered_json::array();
  for (const FaultResponseMetrics& m : s.fault_response) {
    ordered_json o;
    o["start"] = m.onset;
    o["removal"] = opt(m.removal);
    o["max_abs_ez_after_onset"] = opt(m.max_abs_ez_after_onset);
    o["max_abs_ez_after_removal"] = opt(m.max_abs_ez_after_removal);
    resp.push_back(o);
  }
  j["fault_response"] = resp;
  if (with_timing) {
    ordered_json t;
    t["wall_time_s"] = s.wall_time_s;
    t["real_time_factor"] = s.real_time_factor;
    j["timing"] = t;
  }
  return j.dump(2) + "\n";
}

}  // namespace supertwist::experiment
