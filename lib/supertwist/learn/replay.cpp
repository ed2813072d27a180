#include "supertwist/learn/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "supertwist/control/thrust_normalizer.hpp"
#include "supertwist/math/rotation.hpp"
#include "supertwist/record/number_format.hpp"

namespace supertwist::learn {
namespace {

constexpr Scalar kNaN = std::numeric_limits<Scalar>::quiet_NaN();

/// Index of the last sample arrived by t, advancing `i` (-1: none yet).
template <class T>
long last_arrived(const Samples<T>& s, Scalar t, long i) {
  while (i + 1 < static_cast<long>(s.size()) && s.arrival_s[static_cast<std::size_t>(i + 1)] <= t) {
    ++i;
  }
  return i;
}

/// Linear-interpolated quantile of sorted values, p in [0, 1].
Scalar quantile(const std::vector<Scalar>& sorted, Scalar p) {
  if (sorted.empty()) return kNaN;
  const Scalar pos = p * static_cast<Scalar>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<Scalar>(lo)) * (sorted[hi] - sorted[lo]);
}

Spread spread_of(std::vector<Scalar> v) {
  std::erase_if(v, [](Scalar x) { return !std::isfinite(x); });
  std::sort(v.begin(), v.end());
  Spread s;
  s.n = v.size();
  if (v.empty()) return s;
  s.median = quantile(v, 0.5);
  s.q05 = quantile(v, 0.05);
  s.q95 = quantile(v, 0.95);
  return s;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

void ReplayOptions::validate() const {
  model.validate();
  observer.validate();
  require(std::isfinite(rate_hz) && rate_hz >= 10.0 && rate_hz <= 10000.0,
          "rate: must be in [10, 10000] Hz");
  require(std::isnan(hover_thrust) || (hover_thrust > 0.0 && hover_thrust < 1.0),
          "hover: must be in (0, 1)");
  require(std::isfinite(min_height) && min_height >= 0.0, "min-height: must be >= 0 m");
  require(std::isfinite(settle_s) && settle_s >= 0.0, "settle: must be >= 0 s");
  require(std::isfinite(before_landing_s) && before_landing_s >= 0.0,
          "before-landing: must be >= 0 s");
  require(std::isfinite(max_speed) && max_speed > 0.0, "max-speed: must be > 0 m/s");
  require(std::isfinite(max_accel) && max_accel > 0.0, "max-accel: must be > 0 m/s^2");
  require(std::isfinite(accel_window_s) && accel_window_s > 0.0 && accel_window_s <= 10.0,
          "accel-window: must be in (0, 10] s");
  require(std::isfinite(max_airborne_s) && max_airborne_s > 0.0, "max-airborne: must be > 0 s");
  require(std::isfinite(max_tilt) && max_tilt > 0.0 && max_tilt < 1.5708,
          "max-tilt: must be in (0, 90) deg");
}

ReplayResult replay(const FlightData& data, const ReplayOptions& options) {
  options.validate();
  ReplayResult r;
  r.options = options;
  r.data = data;
  const Scalar h = std::isnan(options.hover_thrust) ? data.configured_hover.value_or(kNaN)
                                                    : options.hover_thrust;
  if (std::isnan(h)) {
    throw DataError(data.source +
                    ": no hover thrust to start from: the log has no MPC_THR_HOVER (give --hover)");
  }
  if (!(h > 0.0 && h < 1.0)) {
    throw DataError(data.source + ": the configured hover thrust " + record::format_number(h) +
                    " is not in (0, 1) (give --hover)");
  }
  r.hover_thrust_used = h;
  Scalar airborne_s = 0.0;
  for (const Interval& a : data.airborne) airborne_s += std::max(0.0, a.length());
  if (!(airborne_s <= options.max_airborne_s)) {
    throw DataError(data.source + ": " + record::format_number(airborne_s / 3600.0) +
                    " h airborne, more than the " +
                    record::format_number(options.max_airborne_s / 3600.0) +
                    " h a replay takes (are its timestamps right?)");
  }
  const Scalar weight = options.model.mass_kg * options.model.gravity;
  const Scalar dt = 1.0 / options.rate_hz;
  control::ThrustLossObserver observer(options.model, options.observer);

  for (std::size_t f = 0; f < data.airborne.size(); ++f) {
    const Interval air = data.airborne[f];
    observer.reset();
    long iv = -1, ia = -1, iw = -1, it = -1, ih = -1;
    long last_v = -1, iv_old = 0;
    IntervalWalk injected_fault(data.injected_fault);
    GroundClearance ground(air, options.min_height, options.settle_s, options.before_landing_s);
    const auto steps = static_cast<long>(std::floor(air.length() / dt));
    for (long k = 0; k <= steps; ++k) {
      const Scalar t = air.start_s + static_cast<Scalar>(k) * dt;
      iv = last_arrived(data.velocity_W, t, iv);
      ia = last_arrived(data.euler, t, ia);
      iw = last_arrived(data.omega_B, t, iw);
      it = last_arrived(data.thrust, t, it);
      ih = last_arrived(data.px4_hover, t, ih);
      if (iv < 0 || ia < 0 || iw < 0 || it < 0) continue;  // a signal has not arrived yet
      const auto uv = static_cast<std::size_t>(iv);
      ReplayRow row;
      row.t = t;
      row.flight = static_cast<int>(f);
      row.fresh = iv != last_v;
      last_v = iv;
      row.age_s = std::max(0.0, t - data.velocity_W.sample_s[uv]);
      row.v_W = data.velocity_W.value[uv];
      row.euler = data.euler.value[static_cast<std::size_t>(ia)];
      row.omega_B = data.omega_B.value[static_cast<std::size_t>(iw)];
      row.thrust = data.thrust.value[static_cast<std::size_t>(it)];
      row.f_th_N = row.thrust * weight / h;
      control::ObserverInput in;
      in.v_W = row.v_W;
      in.euler = row.euler;
      in.omega_B = row.omega_B;
      in.f_th_N = row.f_th_N;
      in.sample_age_s = row.age_s;
      in.fresh = row.fresh;
      if (!observer.update(in, dt)) continue;  // a non-finite sample: skipped, as a step would
      row.observer = observer.output();
      row.hover_thrust = control::effective_hover_thrust(h, row.f_th_N, row.observer.compensated_N);
      row.px4_hover = ih >= 0 ? data.px4_hover.value[static_cast<std::size_t>(ih)] : kNaN;

      // Clear of the ground (height above the takeoff point), acceleration over accel_window_s of
      // arrived samples.
      const bool clear = ground.clear(t, data.position_W.value[uv].z());
      row.height = ground.height();
      const Scalar ts = data.velocity_W.sample_s[uv];
      while (iv_old + 1 <= iv && data.velocity_W.sample_s[static_cast<std::size_t>(iv_old + 1)] <=
                                     ts - options.accel_window_s) {
        ++iv_old;
      }
      const auto uo = static_cast<std::size_t>(iv_old);
      const Scalar span = ts - data.velocity_W.sample_s[uo];
      row.accel = span >= options.accel_window_s
                      ? (row.v_W - data.velocity_W.value[uo]).norm() / span
                      : kNaN;
      const Scalar tilt =
          std::acos(std::clamp(std::cos(row.euler.x()) * std::cos(row.euler.y()), -1.0, 1.0));
      const bool injected = injected_fault.inside(t);
      // A log that starts in the air: clear, but the observer (reset at the start) needs
      // settle_s, and its end stands for the touchdown.
      const bool in_time = air.from_ground || (t >= air.start_s + options.settle_s &&
                                               t <= air.end_s - options.before_landing_s);
      row.near_hover = !injected && clear && in_time && row.v_W.norm() <= options.max_speed &&
                       row.accel <= options.max_accel && tilt <= options.max_tilt &&
                       std::isfinite(row.hover_thrust);
      r.rows.push_back(row);
    }
  }
  if (r.rows.empty()) {
    throw DataError(data.source +
                    ": nothing to replay: no airborne step at which every signal "
                    "(velocity, attitude, body rates, thrust) had arrived");
  }
  std::vector<Scalar> est, px4;
  for (const ReplayRow& row : r.rows) {
    if (!row.near_hover) continue;
    est.push_back(row.hover_thrust);
    px4.push_back(row.px4_hover);
    if (!r.window.empty() && row.t - r.window.back().end_s <= 1.5 * dt) {
      r.window.back().end_s = row.t;
    } else {
      r.window.push_back({row.t, row.t});
    }
  }
  if (est.empty()) {
    throw DataError(
        data.source + ": no near-hover flight: no step " +
        record::format_number(options.min_height) + " m above the takeoff point, " +
        record::format_number(options.settle_s) +
        " s after reaching it, with |v| <= " + record::format_number(options.max_speed) +
        " m/s, |a| <= " + record::format_number(options.max_accel) +
        " m/s^2 and tilt <= " + record::format_number(options.max_tilt * 180.0 / kPi) + " deg");
  }
  r.window_s = static_cast<Scalar>(est.size()) * dt;
  r.estimate = spread_of(est);
  r.px4 = spread_of(px4);
  return r;
}

const std::vector<std::string>& replay_columns() {
  static const std::vector<std::string> kColumns = {"t",
                                                    "flight",
                                                    "fresh",
                                                    "age",
                                                    "vx",
                                                    "vy",
                                                    "vz",
                                                    "phi",
                                                    "theta",
                                                    "psi",
                                                    "p",
                                                    "q",
                                                    "r",
                                                    "thrust",
                                                    "f_th",
                                                    "f_loss_hat",
                                                    "compensated",
                                                    "e_v",
                                                    "v_hat_z",
                                                    "gain_L",
                                                    "hover_thrust",
                                                    "hover_thrust_px4",
                                                    "accel",
                                                    "height",
                                                    "near_hover"};
  return kColumns;
}

std::string replay_log_csv(const ReplayResult& r) {
  std::string out;
  out.reserve(r.rows.size() * 260 + 256);
  const auto& cols = replay_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (i > 0) out += ',';
    out += cols[i];
  }
  out += '\n';
  for (const ReplayRow& row : r.rows) {
    auto num = [&](Scalar v) {
      record::append_number(out, v);
      out += ',';
    };
    auto opt = [&](Scalar v) {  // empty when not known
      if (std::isfinite(v)) record::append_number(out, v);
      out += ',';
    };
    num(row.t);
    num(row.flight);
    num(row.fresh ? 1.0 : 0.0);
    num(row.age_s);
    for (int i = 0; i < 3; ++i) num(row.v_W[i]);
    for (int i = 0; i < 3; ++i) num(row.euler[i]);
    for (int i = 0; i < 3; ++i) num(row.omega_B[i]);
    num(row.thrust);
    num(row.f_th_N);
    num(row.observer.f_loss_hat_N);
    num(row.observer.compensated_N);
    num(row.observer.e_v_Ns);
    num(row.observer.v_hat_z);
    num(row.observer.gain_L);
    opt(row.hover_thrust);
    opt(row.px4_hover);
    opt(row.accel);
    opt(row.height);
    record::append_number(out, row.near_hover ? 1.0 : 0.0);
    out += '\n';
  }
  return out;
}

namespace {

nlohmann::ordered_json spread_json(const Spread& s) {
  using nlohmann::ordered_json;
  if (s.n == 0) return nullptr;
  ordered_json j;
  j["median"] = s.median;
  j["q05"] = s.q05;
  j["q95"] = s.q95;
  j["steps"] = s.n;
  return j;
}

}  // namespace

std::string replay_summary_json(const ReplayResult& r) {
  using nlohmann::ordered_json;
  const ReplayOptions& o = r.options;
  ordered_json j;
  j["kind"] = "replay";
  j["source"] = r.data.source;
  j["format"] = r.data.format;
  j["observer"] = o.observer.design == control::ObserverDesign::kAdaptive ? "adaptive" : "paper";
  j["rate_hz"] = o.rate_hz;
  ordered_json hover;
  hover["estimate"] = r.estimate.median;
  hover["px4"] = r.px4.n > 0 ? ordered_json(r.px4.median) : ordered_json(nullptr);
  hover["configured"] = r.hover_thrust_used;
  hover["configured_from"] = std::isnan(o.hover_thrust) ? r.data.configured_hover_from : "--hover";
  j["hover_thrust"] = hover;
  ordered_json spread;
  spread["estimate"] = spread_json(r.estimate);
  spread["px4"] = spread_json(r.px4);
  j["hover_thrust_spread"] = spread;
  ordered_json window;
  window["seconds"] = r.window_s;
  ordered_json parts = ordered_json::array();
  for (const Interval& w : r.window) parts.push_back({w.start_s, w.end_s});
  window["intervals"] = parts;
  ordered_json crit;
  crit["min_height"] = o.min_height;
  crit["settle_s"] = o.settle_s;
  crit["before_landing_s"] = o.before_landing_s;
  crit["max_speed"] = o.max_speed;
  crit["max_accel"] = o.max_accel;
  crit["accel_window_s"] = o.accel_window_s;
  crit["max_tilt_deg"] = o.max_tilt * 180.0 / kPi;
  window["criteria"] = crit;
  j["window"] = window;
  ordered_json flights = ordered_json::array();
  for (const Interval& a : r.data.airborne) flights.push_back({a.start_s, a.end_s});
  j["airborne"] = flights;
  j["steps"] = r.rows.size();
  j["sources"] = r.data.sources;
  ordered_json model;
  model["mass"] = o.model.mass_kg;
  model["gravity"] = o.model.gravity;
  model["c_lift"] = o.model.aero.c_lift;
  model["c_drag"] = o.model.aero.c_drag;
  j["model"] = model;
  return j.dump(2) + "\n";
}

std::string calibration_fragment(const ReplayResult& r) {
  const Spread& e = r.estimate;
  char buf[512];
  std::string out;
  out += "# Hover thrust from `supertwist calibrate` on " + r.data.source + "\n";
  std::snprintf(buf, sizeof buf,
                "# %.4f, 90 %% of the estimate within [%.4f, %.4f] over %.1f s of near-hover "
                "flight (%zu steps at %g Hz)\n",
                e.median, e.q05, e.q95, r.window_s, e.n, r.options.rate_hz);
  out += buf;
  if (r.px4.n > 0) {
    std::snprintf(
        buf, sizeof buf,
        "# PX4's hover thrust estimator over the window: %.4f (valid at %zu of its steps)\n",
        r.px4.median, r.px4.n);
    out += buf;
  }
  std::snprintf(
      buf, sizeof buf, "# (started from %.4f, %s)\n", r.hover_thrust_used,
      std::isnan(r.options.hover_thrust) ? r.data.configured_hover_from.c_str() : "--hover");
  out += buf;
  out += "thrust:\n  hover: " + record::format_number(std::round(e.median * 1e4) / 1e4) + "\n";
  return out;
}

}  // namespace supertwist::learn
