#include "supertwist/learn/identify.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "supertwist/math/rotation.hpp"
#include "supertwist/record/number_format.hpp"

namespace supertwist::learn {
namespace {

constexpr Scalar kNaN = std::numeric_limits<Scalar>::quiet_NaN();
constexpr Scalar kZ95 = 1.959963984540054;  // the two-sided 95 % quantile of the normal

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

/// The commanded normalised thrust, each command held from its publication until the next, through
/// the first-order lag tau u_f' = u - u_f, integrated exactly; queried at non-decreasing times.
class LaggedThrust {
 public:
  LaggedThrust(const Samples<Scalar>& s, Scalar tau) : s_(s), tau_(tau) {}
  /// u_f(t); NaN before the first command or for a time earlier than the last query.
  Scalar at(Scalar t) {
    if (!started_) {
      if (s_.empty() || t < s_.arrival_s[0]) return kNaN;
      started_ = true;
      t_ = s_.arrival_s[0];
      cmd_ = uf_ = s_.value[0];
      next_ = 1;
    }
    if (t < t_) return kNaN;
    while (next_ < s_.size() && s_.arrival_s[next_] <= t) {
      advance(s_.arrival_s[next_]);
      cmd_ = s_.value[next_];
      ++next_;
    }
    advance(t);
    return uf_;
  }

 private:
  void advance(Scalar t) {
    const Scalar dt = t - t_;
    if (dt > 0.0) {
      uf_ = tau_ > 0.0 ? cmd_ + (uf_ - cmd_) * std::exp(-dt / tau_) : cmd_;
    } else if (tau_ <= 0.0) {
      uf_ = cmd_;
    }
    t_ = std::max(t_, t);
  }
  const Samples<Scalar>& s_;
  Scalar tau_;
  bool started_ = false;
  Scalar t_ = 0.0, cmd_ = 0.0, uf_ = 0.0;
  std::size_t next_ = 0;
};

/// R e3 at time t from the attitude samples either side (by sample time), interpolated and
/// renormalised; NaN outside the samples. Queried at non-decreasing times.
class ThrustAxis {
 public:
  explicit ThrustAxis(const Samples<Vec3>& s) : s_(s) {}
  Vec3 at(Scalar t) {
    const std::size_t n = s_.size();
    if (n == 0 || t < s_.sample_s[0] || t > s_.sample_s[n - 1]) return Vec3::Constant(kNaN);
    while (k_ + 1 < n && s_.sample_s[k_ + 1] <= t) ++k_;
    Vec3 a = math::rotation_from_euler(s_.value[k_]).col(2);
    if (k_ + 1 >= n || s_.sample_s[k_ + 1] <= s_.sample_s[k_]) return a;
    const Vec3 b = math::rotation_from_euler(s_.value[k_ + 1]).col(2);
    const Scalar w = (t - s_.sample_s[k_]) / (s_.sample_s[k_ + 1] - s_.sample_s[k_]);
    const Vec3 m = (1.0 - w) * a + w * b;
    return m / m.norm();
  }

 private:
  const Samples<Vec3>& s_;
  std::size_t k_ = 0;
};

struct Point {
  Scalar t = 0.0;
  Vec3 v = Vec3::Zero();
  Vec3 b = Vec3::Zero();  // R e3
  Scalar u = 0.0;         // lagged normalised thrust
  int interval = 0;
  [[nodiscard]] bool finite() const {
    return std::isfinite(t) && v.allFinite() && b.allFinite() && std::isfinite(u);
  }
};

struct Window {
  std::size_t first = 0, last = 0;  // indices into the points
  int interval = 0;
};

std::string num(Scalar v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string pm(const Estimate& e) { return num(e.value) + " ± " + num(e.ci95, 2); }

}  // namespace

void IdentifyOptions::validate() const {
  require(std::isfinite(mass_kg) && mass_kg > 0.0 && mass_kg <= 1000.0,
          "mass: must be in (0, 1000] kg");
  require(std::isfinite(gravity) && gravity > 0.0 && gravity <= 100.0,
          "gravity: must be in (0, 100] m/s^2");
  require(std::isfinite(motor_lag_s) && motor_lag_s >= 0.0 && motor_lag_s <= 1.0,
          "motor-lag: must be in [0, 1] s");
  require(std::isfinite(window_s) && (window_s == 0.0 || (window_s >= 0.01 && window_s <= 10.0)),
          "window: must be 0 (automatic) or in [0.01, 10] s");
  require(std::isfinite(known_aero.c_lift) && known_aero.c_lift >= 0.0 &&
              std::isfinite(known_aero.c_drag) && known_aero.c_drag >= 0.0,
          "c_lift, c_drag: must be >= 0");
  require(std::isfinite(min_height) && min_height >= 0.0, "min-height: must be >= 0 m");
  require(std::isfinite(settle_s) && settle_s >= 0.0, "settle: must be >= 0 s");
  require(std::isfinite(before_landing_s) && before_landing_s >= 0.0,
          "before-landing: must be >= 0 s");
  require(std::isfinite(min_speed) && min_speed > 0.0, "min-speed: must be > 0 m/s");
  require(std::isfinite(min_manoeuvre_s) && min_manoeuvre_s >= 0.0,
          "min-manoeuvre: must be >= 0 s");
  require(std::isfinite(max_condition) && max_condition > 1.0, "max-condition: must be > 1");
  require(min_windows >= 2, "min-windows: must be >= 2");
}

IdentifyResult identify(const FlightData& data, const IdentifyOptions& o) {
  o.validate();
  IdentifyResult r;
  r.options = o;
  r.source = data.source;
  r.format = data.format;
  r.configured_hover = data.configured_hover;
  r.configured_hover_from = data.configured_hover_from;
  if (data.airborne.empty()) throw DataError(data.source + ": no airborne flight in the log");

  // The samples used, on the velocity samples' times.
  LaggedThrust thrust(data.thrust, o.motor_lag_s);
  ThrustAxis axis(data.euler);
  std::vector<Point> pts;
  pts.reserve(data.velocity_W.size());
  const Samples<Vec3>& vel = data.velocity_W;
  const bool have_position = data.position_W.size() == vel.size();
  std::size_t i = 0;
  // An injected fault and 5 motor time constants after it: the logged thrust is not what the
  // motors made (until they settle).
  IntervalWalk injected_fault(data.injected_fault, 5.0 * o.motor_lag_s);
  for (std::size_t f = 0; f < data.airborne.size(); ++f) {
    const Interval air = data.airborne[f];
    GroundClearance ground(air, o.min_height, o.settle_s, o.before_landing_s);
    for (; i < vel.size() && vel.sample_s[i] <= air.end_s; ++i) {
      const Scalar t = vel.sample_s[i];
      if (t < air.start_s) continue;
      const Scalar u = thrust.at(t);  // queried in time order
      const Vec3 b = axis.at(t);
      bool use = ground.clear(t, have_position ? data.position_W.value[i].z() : kNaN);
      const bool injected = injected_fault.inside(t);  // advanced at every sample
      if (use && injected) {
        r.fault_samples += 1;
        use = false;
      }
      if (!use) continue;
      pts.push_back({t, vel.value[i], b, u, static_cast<int>(f)});
    }
  }
  if (pts.empty()) {
    throw DataError(data.source + ": no usable flight: no velocity sample " +
                    record::format_number(o.min_height) + " m above the takeoff point, " +
                    record::format_number(o.settle_s) + " s after reaching it and " +
                    record::format_number(o.before_landing_s) + " s before touchdown");
  }

  // The window: window_s, or (0) at least 0.25 s and 5 sample intervals (the median's).
  std::vector<Scalar> spacing;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    if (pts[k + 1].interval == pts[k].interval) spacing.push_back(pts[k + 1].t - pts[k].t);
  }
  std::sort(spacing.begin(), spacing.end());
  const Scalar median_dt = spacing.empty() ? 0.0 : spacing[spacing.size() / 2];
  r.sample_interval_s = median_dt;
  r.window_s = o.window_s > 0.0 ? o.window_s : std::max(0.25, 5.0 * median_dt);
  const Scalar window_s = r.window_s;
  // Consecutive windows sharing no sample; a gap (more than 2.5 median intervals, and more than a
  // quarter of the window) or a non-finite sample drops the window.
  std::vector<Window> windows;
  const Scalar max_gap = std::min(0.5 * window_s, std::max(0.25 * window_s, 2.5 * median_dt));
  std::size_t start = 0;
  while (start < pts.size()) {
    std::size_t j = start;
    std::size_t restart = 0;  // where the next window starts when this one is dropped
    bool bad = !pts[start].finite();
    if (bad) restart = start + 1;
    while (!bad && j + 1 < pts.size() && pts[j].t - pts[start].t < window_s - 1e-9) {
      const Point& next = pts[j + 1];
      if (!next.finite()) {
        bad = true;
        restart = j + 2;  // past the bad sample
      } else if (next.interval != pts[start].interval || next.t - pts[j].t > max_gap) {
        bad = true;
        restart = j + 1;  // at the sample after the gap
      }
      ++j;
    }
    if (bad) {
      ++r.dropped_windows;
      start = restart;
      continue;
    }
    if (pts[j].t - pts[start].t < window_s - 1e-9) break;  // the short tail
    windows.push_back({start, j, pts[start].interval});
    start = j + 1;
  }
  r.windows = windows.size();
  if (windows.size() < o.min_windows) {
    throw DataError(data.source + ": too little usable flight: " + std::to_string(windows.size()) +
                    " windows of " + num(window_s, 3) + " s (at least " +
                    std::to_string(o.min_windows) + " needed)");
  }

  // The rows: y = Δv + g e3 Δt = A θ.
  const bool all = o.fit == IdentifyFit::kAll;
  const int p = all ? 3 : 1;
  const auto rows = static_cast<Eigen::Index>(3 * windows.size());
  Eigen::MatrixXd A(rows, p);
  Eigen::VectorXd y(rows);
  for (std::size_t w = 0; w < windows.size(); ++w) {
    const Window& win = windows[w];
    Vec3 i_thrust = Vec3::Zero(), i_drag = Vec3::Zero();
    Scalar i_lift = 0.0;
    for (std::size_t k = win.first; k < win.last; ++k) {
      const Point& a = pts[k];
      const Point& b = pts[k + 1];
      const Scalar h = 0.5 * (b.t - a.t);
      i_thrust += h * (a.u * a.b + b.u * b.b);
      i_drag += h * (a.v.norm() * a.v + b.v.norm() * b.v);
      i_lift += h * (a.v.squaredNorm() + b.v.squaredNorm());
      if (0.5 * (a.v.head<2>().norm() + b.v.head<2>().norm()) >= o.min_speed) {
        r.manoeuvre_s += b.t - a.t;
      }
    }
    for (std::size_t k = win.first; k <= win.last; ++k) {
      r.max_speed = std::max(r.max_speed, pts[k].v.norm());
      r.max_horizontal_speed = std::max(r.max_horizontal_speed, pts[k].v.head<2>().norm());
    }
    const Scalar dt = pts[win.last].t - pts[win.first].t;
    r.seconds += dt;
    Vec3 dv = pts[win.last].v - pts[win.first].v;
    dv.z() += o.gravity * dt;
    const Vec3 lift(0.0, 0.0, i_lift);
    for (int a = 0; a < 3; ++a) {
      const auto row = static_cast<Eigen::Index>(3 * w + static_cast<std::size_t>(a));
      A(row, 0) = i_thrust[a];
      if (all) {
        A(row, 1) = -i_drag[a];
        A(row, 2) = -lift[a];
        y(row) = dv[a];
      } else {
        y(row) =
            dv[a] + (o.known_aero.c_drag * i_drag[a] + o.known_aero.c_lift * lift[a]) / o.mass_kg;
      }
    }
  }

  if (all && r.manoeuvre_s < o.min_manoeuvre_s) {
    throw DataError(data.source +
                    ": C_L and C_D are not identifiable from this log: it has no horizontal "
                    "manoeuvre (max horizontal speed " +
                    num(r.max_horizontal_speed, 2) + " m/s; " + num(r.manoeuvre_s, 2) +
                    " s at or above " + record::format_number(o.min_speed) + " m/s, at least " +
                    record::format_number(o.min_manoeuvre_s) +
                    " s needed); fit the hover thrust alone with --only hover");
  }
  // Condition of the column-scaled regressors: how nearly collinear they are.
  const Eigen::VectorXd norms = A.colwise().norm().transpose();
  if ((norms.array() <= 0.0).any()) {
    throw DataError(data.source + ": a regressor is zero over every window (no thrust" +
                    std::string(all ? " or no motion" : "") + ")");
  }
  const Eigen::MatrixXd As = A * norms.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(As);
  const Eigen::VectorXd& sv = svd.singularValues();
  r.condition = sv(0) / sv(sv.size() - 1);
  if (!(r.condition <= o.max_condition)) {
    throw DataError(data.source +
                    ": C_L and C_D are not identifiable from this log: thrust, drag and lift "
                    "regressors nearly collinear (condition number " +
                    num(r.condition, 3) + ", at most " + num(o.max_condition, 3) +
                    "); fit the hover thrust alone with --only hover");
  }

  const Eigen::MatrixXd AtA = A.transpose() * A;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(AtA);
  const Eigen::VectorXd theta = ldlt.solve(A.transpose() * y);
  const Eigen::VectorXd res = y - A * theta;
  const Scalar rss = res.squaredNorm();
  const Scalar sigma2 = rss / static_cast<Scalar>(rows - p);
  const Eigen::MatrixXd cov = sigma2 * ldlt.solve(Eigen::MatrixXd::Identity(p, p));
  r.residual_rms = std::sqrt(rss / static_cast<Scalar>(rows));
  r.residual_rms_accel = r.residual_rms / (r.seconds / static_cast<Scalar>(windows.size()));

  // Lag-1 autocorrelation of the residuals of consecutive windows (same flight), every axis.
  Scalar num_rho = 0.0;
  for (std::size_t w = 0; w + 1 < windows.size(); ++w) {
    if (windows[w + 1].interval != windows[w].interval) continue;
    for (std::size_t a = 0; a < 3; ++a) {
      num_rho += res(static_cast<Eigen::Index>(3 * w + a)) *
                 res(static_cast<Eigen::Index>(3 * (w + 1) + a));
    }
  }
  r.autocorrelation = rss > 0.0 ? num_rho / rss : 0.0;
  const Scalar rho = std::clamp(r.autocorrelation, 0.0, 0.99);
  r.ci_inflation = std::sqrt((1.0 + rho) / (1.0 - rho));

  if (!(theta(0) > 0.0)) {
    throw DataError(data.source + ": the fitted thrust gain g/h is " + num(theta(0)) +
                    " (not positive): the thrust does not explain the flight");
  }
  auto ci = [&](int k) { return kZ95 * std::sqrt(std::max(0.0, cov(k, k))) * r.ci_inflation; };
  r.hover.value = o.gravity / theta(0);
  r.hover.ci95 = o.gravity / (theta(0) * theta(0)) * ci(0);
  r.aero_fitted = all;
  if (all) {
    r.c_drag = {o.mass_kg * theta(1), o.mass_kg * ci(1)};
    r.c_lift = {o.mass_kg * theta(2), o.mass_kg * ci(2)};
    for (const auto& [name, e] : {std::pair{"C_L", r.c_lift}, std::pair{"C_D", r.c_drag}}) {
      if (!(e.ci95 < std::abs(e.value))) {
        throw DataError(data.source + ": " + name + " is not identifiable from this log: " + pm(e) +
                        " (its 95 % interval includes zero); fly a longer or faster " +
                        "horizontal manoeuvre, or fit the hover thrust alone with --only hover");
      }
    }
  } else {
    r.c_drag.value = o.known_aero.c_drag;
    r.c_lift.value = o.known_aero.c_lift;
  }
  return r;
}

namespace {

/// Rounded to 4 significant digits, in the shortest form that reads back to it.
std::string rounded(Scalar v) { return record::format_number(std::stod(num(v, 4))); }

}  // namespace

std::string identification_summary(const IdentifyResult& r) {
  std::string out;
  out += "identified from " + r.source + " (" + r.format + ", " + std::to_string(r.windows) +
         " windows of " + num(r.window_s, 3) + " s, " + num(r.seconds, 3) + " s of flight)\n";
  out += "  hover thrust  " + pm(r.hover) + " (95 %)";
  if (r.configured_hover) {
    out += "; the log's thrust normalised with " + num(*r.configured_hover) + " (" +
           r.configured_hover_from + ")";
  }
  out += "\n";
  if (r.aero_fitted) {
    out += "  c_lift        " + pm(r.c_lift) + " N s^2/m^2 (95 %, for mass " +
           record::format_number(r.options.mass_kg) + " kg)\n";
    out += "  c_drag        " + pm(r.c_drag) + " N s^2/m^2 (95 %, for mass " +
           record::format_number(r.options.mass_kg) + " kg)\n";
  } else {
    out += "  c_lift, c_drag not fitted (--only hover): taken as " + num(r.c_lift.value) + ", " +
           num(r.c_drag.value) + " N s^2/m^2\n";
  }
  out += "  residual RMS  " + num(r.residual_rms, 3) + " m/s per window (" +
         num(r.residual_rms_accel, 3) + " m/s^2), condition number " + num(r.condition, 3) +
         ", lag-1 autocorrelation " + num(r.autocorrelation, 2) + " (intervals x" +
         num(r.ci_inflation, 3) + ")\n";
  if (r.fault_samples > 0) {
    out += "  left out: " + std::to_string(r.fault_samples) +
           " samples during an injected fault (the logged thrust is not the motors')\n";
  }
  out += "  max speed " + num(r.max_speed, 3) + " m/s (horizontal " +
         num(r.max_horizontal_speed, 3) + " m/s), motor lag " +
         record::format_number(r.options.motor_lag_s) + " s\n";
  return out;
}

std::string identification_fragment(const IdentifyResult& r) {
  const IdentifyOptions& o = r.options;
  std::string out;
  out += "# Identified by `supertwist identify` from " + r.source + " (" + r.format + ")\n";
  out += "# (1b) fitted over " + std::to_string(r.windows) + " windows of " + num(r.window_s, 3) +
         " s (" + num(r.seconds, 3) + " s of flight), motor lag " +
         record::format_number(o.motor_lag_s) + " s, mass " + record::format_number(o.mass_kg) +
         " kg, gravity " + record::format_number(o.gravity) + " m/s^2\n";
  out += "# residual RMS " + num(r.residual_rms, 3) + " m/s per window (" +
         num(r.residual_rms_accel, 3) + " m/s^2), condition number " + num(r.condition, 3) +
         ", 95 % intervals x" + num(r.ci_inflation, 3) + " for the residuals' correlation\n";
  out += "# hover " + pm(r.hover);
  if (r.aero_fitted) {
    out += ", c_lift " + pm(r.c_lift) + ", c_drag " + pm(r.c_drag) + " (95 %)\n";
  } else {
    out += " (95 %); c_lift and c_drag not fitted (taken as " + num(r.c_lift.value) + ", " +
           num(r.c_drag.value) + ")\n";
  }
  if (r.fault_samples > 0) {
    out += "# " + std::to_string(r.fault_samples) +
           " samples during an injected fault left out (the logged thrust is not the motors')\n";
  }
  if (r.configured_hover) {
    out += "# the log's thrust was normalised with hover " + num(*r.configured_hover) + " (" +
           r.configured_hover_from + ")\n";
  }
  out += "thrust:\n  hover: " + record::format_number(std::round(r.hover.value * 1e4) / 1e4) + "\n";
  if (r.aero_fitted) {
    out += "model:\n";
    out += "  mass: " + record::format_number(o.mass_kg) + "\n";
    out += "  c_lift: " + rounded(std::max(0.0, r.c_lift.value)) + "\n";
    out += "  c_drag: " + rounded(std::max(0.0, r.c_drag.value)) + "\n";
  }
  // The simulator's plant with the same (1b): F = 4 motor_max_thrust T, so T = h hovers it.
  const Scalar f_max = o.mass_kg * o.gravity / (4.0 * r.hover.value);
  out += "# To fly a simulated copy of this vehicle, the plant with the same dynamics:\n";
  out += "# vehicle:\n";
  out += "#   mass: " + record::format_number(o.mass_kg) + "\n";
  out += "#   motor_max_thrust: " + rounded(f_max) + "   # M g / (4 hover)\n";
  if (o.motor_lag_s > 0.0) {
    out += "#   motor_time_constant: " + record::format_number(o.motor_lag_s) + "\n";
  }
  out += "#   c_lift: " + rounded(std::max(0.0, r.c_lift.value)) + "\n";
  out += "#   c_drag: " + rounded(std::max(0.0, r.c_drag.value)) + "\n";
  return out;
}

}  // namespace supertwist::learn
