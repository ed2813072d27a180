#include "supertwist/experiment/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

#include "supertwist/record/number_format.hpp"

namespace supertwist::experiment {

using record::format_number;

std::unique_ptr<control::Trajectory> TrajectorySpec::make() const {
  switch (kind) {
    case TrajectoryKind::kHover:
      return std::make_unique<control::HoverTrajectory>(hover_position, hover_yaw);
    case TrajectoryKind::kLemniscate:
      return std::make_unique<control::LemniscateTrajectory>(lemniscate);
    case TrajectoryKind::kCircle:
    default:
      return std::make_unique<control::CircleTrajectory>(circle);
  }
}

namespace {

constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();
constexpr Scalar kDeg = kPi / 180.0;

/// An allowed interval, with open or closed ends, that can describe itself.
struct Range {
  Scalar lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  [[nodiscard]] bool contains(Scalar v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  [[nodiscard]] std::string describe() const {
    return std::string(lo_open ? "(" : "[") + (std::isinf(lo) ? "-inf" : format_number(lo)) + ", " +
           (std::isinf(hi) ? "inf" : format_number(hi)) + (hi_open ? ")" : "]");
  }
};
Range closed(Scalar lo, Scalar hi) { return {lo, hi, false, false}; }
Range positive(Scalar hi = kInf) { return {0.0, hi, true, false}; }
Range non_negative(Scalar hi = kInf) { return {0.0, hi, false, false}; }
const Range kAnyFinite{};

/// A quoted ('20' or "20") or otherwise non-plain scalar: yaml-cpp tags it "!" (a plain one "?").
/// Where a number, an integer or a boolean is read, such a scalar is a string, and an error.
bool quoted(const YAML::Node& c) { return c.IsScalar() && c.Tag() == "!"; }

/// A YAML node with its key path, the keys read from it, and the file for error messages.
class Node {
 public:
  Node(const YAML::Node& n, std::string path, const std::string* file)
      : n_(n), path_(std::move(path)), file_(file) {}

  [[noreturn]] void fail(const std::string& msg) const { fail_at(n_, path_, msg); }
  [[noreturn]] void fail_at(const YAML::Node& at, const std::string& path, const std::string& msg) const {
    const YAML::Mark m = at.Mark();
    std::string where = *file_;
    if (m.line >= 0) where += ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
    throw ScenarioError(where + ": " + (path.empty() ? std::string("(top level)") : path) + ": " + msg);
  }

  void require_map() const {
    if (!n_.IsMap()) fail("must be a mapping of keys to values");
  }
  [[nodiscard]] bool has(const char* key) const { return n_.IsMap() && n_[key].IsDefined(); }
  [[nodiscard]] std::string sub(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  /// The child mapping `key` (marked as read); an absent key gives an empty mapping.
  Node map(const char* key) {
    used_.insert(key);
    YAML::Node c = n_[key];
    if (!c.IsDefined() || c.IsNull()) return Node(YAML::Node(YAML::NodeType::Map), sub(key), file_);
    Node child(c, sub(key), file_);
    child.require_map();
    return child;
  }
  /// Marks `key` read and returns its node (undefined if absent).
  YAML::Node take(const char* key) {
    used_.insert(key);
    return n_[key];
  }

  void number(const char* key, Scalar& out, const Range& r, Scalar scale = 1.0) {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return;
    const Scalar v = parse_number(c, sub(key));
    if (!r.contains(v)) fail_at(c, sub(key), format_number(v) + " is out of range (allowed " + r.describe() + ")");
    out = v * scale;
  }
  void integer(const char* key, long long& out, long long lo, long long hi) {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return;
    if (!c.IsScalar()) fail_at(c, sub(key), "must be an integer");
    if (quoted(c))
      fail_at(c, sub(key), "must be an integer, not a string (write it without quotes)");
    const std::string& s = c.Scalar();
    long long v = 0;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size()) {
      fail_at(c, sub(key), "'" + s + "' is not an integer");
    }
    if (v < lo || v > hi) {
      fail_at(c, sub(key), s + " is out of range (allowed [" + std::to_string(lo) + ", " + std::to_string(hi) + "])");
    }
    out = v;
  }
  void integer(const char* key, int& out, int lo, int hi) {
    long long v = out;
    integer(key, v, lo, hi);
    out = static_cast<int>(v);
  }
  void vec3(const char* key, Vec3& out, const Range& r, Scalar scale = 1.0) {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return;
    if (!c.IsSequence() || c.size() != 3) fail_at(c, sub(key), "must be a list of 3 numbers [x, y, z]");
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string p = sub(key) + "[" + std::to_string(i) + "]";
      const Scalar v = parse_number(c[i], p);
      if (!r.contains(v)) fail_at(c[i], p, format_number(v) + " is out of range (allowed " + r.describe() + ")");
      out(static_cast<int>(i)) = v * scale;
    }
  }
  void text(const char* key, std::string& out) {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return;
    if (!c.IsScalar()) fail_at(c, sub(key), "must be a string");
    out = c.Scalar();
  }
  template <typename T>
  bool choice(const char* key, T& out, std::initializer_list<std::pair<const char*, T>> options) {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return false;
    std::string allowed;
    for (const auto& [name, value] : options) {
      if (c.IsScalar() && c.Scalar() == name) {
        out = value;
        return true;
      }
      allowed += (allowed.empty() ? "" : ", ") + std::string(name);
    }
    fail_at(c, sub(key), "'" + (c.IsScalar() ? c.Scalar() : std::string("<not a string>")) +
                             "' is not one of: " + allowed);
  }

  /// Rejects any key that no reader asked for.
  void done() const {
    if (!n_.IsMap()) return;
    for (const auto& kv : n_) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "<non-scalar key>";
      if (!used_.count(k)) {
        std::string known;
        for (const auto& u : used_) known += (known.empty() ? "" : ", ") + u;
        fail_at(kv.first, sub(k.c_str()), "unknown key (known here: " + known + ")");
      }
    }
  }

  [[nodiscard]] const YAML::Node& yaml() const { return n_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  Scalar parse_number(const YAML::Node& c, const std::string& path) const {
    if (!c.IsScalar()) fail_at(c, path, "must be a number");
    if (quoted(c)) fail_at(c, path, "must be a number, not a string (write it without quotes)");
    const std::string& s = c.Scalar();
    const std::string low = [&] {
      std::string l = s;
      std::transform(l.begin(), l.end(), l.begin(), [](unsigned char ch) { return std::tolower(ch); });
      return l;
    }();
    if (low == ".inf" || low == "+.inf" || low == "-.inf" || low == ".nan" || low == "inf" ||
        low == "nan" || low == "-inf" || low == "infinity") {
      fail_at(c, path, "'" + s + "' is not finite (must be a finite number)");
    }
    Scalar v = 0.0;
    const char* b = s.data();
    if (!s.empty() && s[0] == '+') ++b;  // YAML allows a leading plus sign
    const auto res = std::from_chars(b, s.data() + s.size(), v);
    if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size()) {
      fail_at(c, path, "'" + s + "' is not a number");
    }
    if (!std::isfinite(v)) fail_at(c, path, "'" + s + "' is not finite (must be a finite number)");
    return v;
  }

  YAML::Node n_;
  std::string path_;
  const std::string* file_;
  std::set<std::string> used_;
};

// ---- sections ---------------------------------------------------------------------------------

void read_rates(Node n, sim::Rates& r) {
  n.integer("physics", r.physics_hz, 1, 1000000);
  n.integer("inner_loop", r.inner_loop_hz, 1, 1000000);
  n.integer("controller", r.controller_hz, 1, 1000000);
  n.integer("mocap", r.mocap_hz, 1, 1000000);
  auto divides = [&](const char* key, int rate) {
    if (rate > r.physics_hz || r.physics_hz % rate != 0) {
      n.fail_at(n.has(key) ? n.yaml()[key] : n.yaml(), n.sub(key),
                std::to_string(rate) + " Hz does not divide the physics rate " +
                    std::to_string(r.physics_hz) + " Hz (allowed: a divisor of rates.physics)");
    }
  };
  divides("controller", r.controller_hz);
  divides("inner_loop", r.inner_loop_hz);
  if (r.mocap_hz > r.physics_hz) {
    n.fail_at(n.has("mocap") ? n.yaml()["mocap"] : n.yaml(), n.sub("mocap"),
              "must not exceed rates.physics (" + std::to_string(r.physics_hz) + " Hz)");
  }
  n.done();
}

void read_vehicle(Node n, sim::VehicleParams& v) {
  n.number("mass", v.mass_kg, positive(1000.0));
  Vec3 j = v.inertia_kgm2.diagonal();
  n.vec3("inertia", j, positive(1000.0));
  v.inertia_kgm2 = j.asDiagonal();
  n.number("arm_length", v.arm_length_m, positive(10.0));
  n.number("motor_max_thrust", v.max_thrust_per_motor_N, positive(10000.0));
  n.number("motor_time_constant", v.motor_time_constant_s, positive(10.0));
  n.number("yaw_moment_coefficient", v.yaw_moment_coefficient_m, non_negative(1.0));
  n.number("thrust_model_factor", v.thrust_model_factor, closed(0.0, 1.0));
  n.number("gravity", v.gravity, non_negative(100.0));
  n.number("c_lift", v.aero.c_lift, non_negative(100.0));
  n.number("c_drag", v.aero.c_drag, non_negative(100.0));
  n.done();
  if (v.mass_kg * v.gravity >= v.max_total_thrust_N()) {
    n.fail("the four motors (" + format_number(v.max_total_thrust_N()) +
           " N) cannot lift the weight (" + format_number(v.mass_kg * v.gravity) + " N)");
  }
}

void read_rate_controller(Node n, sim::RateControllerParams& p) {
  n.vec3("p", p.p_gain, non_negative(100.0));
  n.vec3("i", p.i_gain, non_negative(100.0));
  n.vec3("d", p.d_gain, non_negative(100.0));
  n.vec3("ff", p.ff_gain, non_negative(100.0));
  n.vec3("k", p.k_gain, positive(100.0));
  n.vec3("i_limit", p.i_limit, non_negative(1.0));
  n.number("d_cutoff", p.d_cutoff_hz, positive(100000.0));
  n.done();
}

void read_sensors(Node n, sim::SensorParams& s) {
  n.number("position_noise", s.mocap.position_sigma_m, non_negative(1.0));
  n.number("attitude_noise_deg", s.mocap.attitude_sigma_rad, non_negative(10.0), kDeg);
  n.number("velocity_noise", s.mocap.velocity_sigma_mps, non_negative(10.0));
  n.number("latency", s.mocap.latency_s, non_negative(0.25));
  n.number("gyro_noise", s.gyro.sigma_radps, non_negative(10.0));
  n.done();
}

void read_observer(Node n, control::ObserverParams& o) {
  if (n.has("f1_bar") && (n.has("alpha") || n.has("beta"))) {
    n.fail_at(n.yaml()["f1_bar"], n.sub("f1_bar"), "give either f1_bar (Remark 1) or alpha and beta, not both");
  }
  Scalar f1 = -1.0;
  n.number("f1_bar", f1, positive(1e6));
  if (f1 > 0) o = [&] {
    control::ObserverParams d = control::ObserverParams::from_fault_rate_bound(f1);
    d.v1_limit_ratio = o.v1_limit_ratio;
    d.initial_loss_N = o.initial_loss_N;
    return d;
  }();
  n.number("alpha", o.alpha, positive(1e6));
  n.number("beta", o.beta, positive(1e6));
  n.number("v1_limit_ratio", o.v1_limit_ratio, positive(100.0));
  n.number("initial_loss", o.initial_loss_N, closed(-1e4, 1e4));
  n.done();
}

void read_controller(Node n, control::PositionControllerParams& c) {
  if (n.has("d1") && (n.has("k1") || n.has("k2"))) {
    n.fail_at(n.yaml()["d1"], n.sub("d1"), "give either d1 (Remark 1) or k1 and k2, not both");
  }
  n.vec3("lambda", c.lambda, positive(1e4));
  n.number("lambda_omega", c.lambda_omega, positive(1e4));
  Vec3 d1 = Vec3::Constant(-1.0);
  n.vec3("d1", d1, positive(1e6));
  if (d1.x() > 0) c.set_gains_from_d1(d1);
  n.vec3("k1", c.k1, positive(1e6));
  n.vec3("k2", c.k2, positive(1e6));
  n.number("max_tilt_deg", c.max_tilt_rad, {0.0, 89.9, true, false}, kDeg);
  n.number("min_vertical_accel", c.min_vertical_accel, positive(100.0));
  n.number("thrust_min", c.thrust_min_N, non_negative(1e5));
  n.number("thrust_max", c.thrust_max_N, positive(1e5));
  n.number("w_limit", c.w_limit, positive(1e4));
  n.number("max_body_rate_deg", c.max_body_rate, positive(1e5), kDeg);
  n.done();
  if (!(c.thrust_max_N > c.thrust_min_N)) {
    n.fail("thrust_max (" + format_number(c.thrust_max_N) + ") must be > thrust_min (" +
           format_number(c.thrust_min_N) + ")");
  }
}

void read_pid(Node n, control::CascadedPidParams& p) {
  n.vec3("pos_p", p.pos_p, non_negative(1e3));
  n.vec3("vel_p", p.vel_p, non_negative(1e3));
  n.vec3("vel_i", p.vel_i, non_negative(1e3));
  n.vec3("vel_d", p.vel_d, non_negative(1e3));
  n.vec3("att_p", p.att_p, non_negative(1e3));
  n.number("max_vel_xy", p.max_vel_xy, positive(1e3));
  n.number("max_vel_up", p.max_vel_up, positive(1e3));
  n.number("max_vel_down", p.max_vel_down, positive(1e3));
  n.number("max_tilt_deg", p.max_tilt_rad, {0.0, 89.9, true, false}, kDeg);
  n.number("vel_deriv_cutoff", p.vel_deriv_cutoff_hz, positive(1e4));
  n.number("integral_limit", p.integral_limit, positive(1e3));
  n.number("max_body_rate_deg", p.max_body_rate, positive(1e5), kDeg);
  n.done();
}

void read_trajectory(Node n, TrajectorySpec& t) {
  n.choice("type", t.kind, {std::pair{"circle", TrajectoryKind::kCircle},
                            std::pair{"lemniscate", TrajectoryKind::kLemniscate},
                            std::pair{"hover", TrajectoryKind::kHover}});
  const Range pos = closed(-1e5, 1e5);
  switch (t.kind) {
    case TrajectoryKind::kCircle:
      n.vec3("center", t.circle.center, pos);
      n.number("radius", t.circle.radius, positive(1e4));
      n.number("angular_rate", t.circle.angular_rate, closed(-100.0, 100.0));
      if (t.circle.angular_rate == 0.0) n.fail_at(n.yaml()["angular_rate"], n.sub("angular_rate"), "must be non-zero");
      n.number("phase", t.circle.phase, closed(-100.0, 100.0));
      n.number("yaw", t.circle.yaw, closed(-10.0, 10.0));
      break;
    case TrajectoryKind::kLemniscate:
      n.vec3("center", t.lemniscate.center, pos);
      n.number("half_width", t.lemniscate.half_width, positive(1e4));
      n.number("period", t.lemniscate.period, positive(1e6));
      n.number("yaw", t.lemniscate.yaw, closed(-10.0, 10.0));
      break;
    case TrajectoryKind::kHover:
      n.vec3("position", t.hover_position, pos);
      n.number("yaw", t.hover_yaw, closed(-10.0, 10.0));
      break;
  }
  n.done();
}

void read_profile(Node& n, fault::Profile& p, Scalar duration, FaultShape shape) {
  // The defaults (paper: 15-45 s) are clipped to a shorter flight.
  p.t_start_s = std::min(p.t_start_s, duration);
  p.t_end_s = std::min(p.t_end_s, duration);
  n.number("start", p.t_start_s, closed(0.0, duration));
  n.number("end", p.t_end_s, closed(0.0, duration));
  if (p.t_end_s < p.t_start_s) {
    n.fail_at(n.has("end") ? n.yaml()["end"] : n.yaml(), n.sub("end"),
              format_number(p.t_end_s) + " is before start " + format_number(p.t_start_s));
  }
  p.ramp_s = shape == FaultShape::kAbrupt ? 0.1 : std::max(1e-3, 0.5 * (p.t_end_s - p.t_start_s));
  n.number("ramp", p.ramp_s, positive(1e5));
}

void read_fault(Node n, Scenario& s) {
  fault::ThrustFault& f = s.config.fault;
  n.choice("type", f.type, {std::pair{"none", fault::FaultType::kNone},
                            std::pair{"additive", fault::FaultType::kAdditive},
                            std::pair{"effectiveness", fault::FaultType::kEffectiveness}});
  n.choice("shape", s.fault_shape, {std::pair{"abrupt", FaultShape::kAbrupt}, std::pair{"gradual", FaultShape::kGradual}});
  f.profile.magnitude = f.type == fault::FaultType::kEffectiveness ? 0.10 : (f.type == fault::FaultType::kNone ? 0.0 : 1.0);
  n.number("magnitude", f.profile.magnitude,
           f.type == fault::FaultType::kEffectiveness ? closed(0.0, 1.0) : closed(-50.0, 50.0));
  read_profile(n, f.profile, s.config.duration_s, s.fault_shape);
  n.done();
  if (f.type == fault::FaultType::kNone) f.profile.magnitude = 0.0;
}

// motor_faults: [{motor, dk, shape, start, end, ramp}], motor i delivering (1 - dk) of its thrust.
// Motors are numbered as PX4's quad X (quadrotor_model.hpp), seen from above, x forward:
//   motor 1 front-right, spins counter-clockwise;   motor 3 front-left, spins clockwise;
//   motor 2 rear-left,   spins counter-clockwise;   motor 4 rear-right, spins clockwise.
//        3 (CW)   front   1 (CCW)
//                   ^ x
//        2 (CCW)   rear   4 (CW)
void read_motor_faults(Node& parent, Scenario& s, const std::string* file) {
  YAML::Node list = parent.take("motor_faults");
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) parent.fail_at(list, "motor_faults", "must be a list of {motor, dk, start, end, ramp}");
  std::set<long long> seen;
  for (std::size_t i = 0; i < list.size(); ++i) {
    Node n(list[i], "motor_faults[" + std::to_string(i) + "]", file);
    n.require_map();
    long long motor = 0;
    // A present but empty key (`motor:` or `motor: ~`) is missing too: integer() leaves `motor`
    // at 0 for a null, and dk[motor - 1] would then be written out of bounds.
    if (!n.has("motor") || n.yaml()["motor"].IsNull())
      n.fail(
          "needs 'motor' (1 to 4, PX4 quad-X numbering: 1 front-right, 2 rear-left, 3 front-left, "
          "4 rear-right)");
    n.integer("motor", motor, 1, 4);
    if (!seen.insert(motor).second) n.fail_at(n.yaml()["motor"], n.sub("motor"), "motor " + std::to_string(motor) + " listed twice");
    FaultShape shape = FaultShape::kAbrupt;
    n.choice("shape", shape, {std::pair{"abrupt", FaultShape::kAbrupt}, std::pair{"gradual", FaultShape::kGradual}});
    fault::Profile& p = s.config.motor_faults.dk[static_cast<std::size_t>(motor - 1)];
    p.magnitude = 0.2;
    n.number("dk", p.magnitude, closed(0.0, 1.0));
    read_profile(n, p, s.config.duration_s, shape);
    n.done();
  }
}

void read_compensation(Node n, fault::CompensationWindow& c, Scalar duration) {
  c.t_on_s = std::min(c.t_on_s, duration);
  c.t_off_s = std::min(c.t_off_s, duration);
  n.number("on", c.t_on_s, closed(0.0, duration));
  YAML::Node off = n.yaml()["off"];
  if (off.IsDefined() && off.IsScalar() && off.Scalar() == "never") {
    n.take("off");
    c.t_off_s = kInf;
  } else {
    n.number("off", c.t_off_s, closed(0.0, duration));
  }
  if (c.t_off_s < c.t_on_s) n.fail("off (" + format_number(c.t_off_s) + ") is before on (" + format_number(c.t_on_s) + ")");
  n.done();
}

void read_phases(Node& parent, Scenario& s) {
  YAML::Node list = parent.take("phases");
  if (!list.IsDefined() || list.IsNull()) {
    // Default: the paper's four phases, clipped to the duration.
    std::vector<Phase> clipped;
    for (const Phase& p : s.phases) {
      if (p.t0 < s.config.duration_s) clipped.push_back({p.t0, std::min(p.t1, s.config.duration_s)});
    }
    s.phases = clipped;
    return;
  }
  if (!list.IsSequence() || list.size() == 0) parent.fail_at(list, "phases", "must be a non-empty list of [t0, t1] pairs");
  s.phases.clear();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = "phases[" + std::to_string(i) + "]";
    const YAML::Node item = list[i];
    if (!item.IsSequence() || item.size() != 2) parent.fail_at(item, path, "must be a pair [t0, t1] in seconds");
    Scalar t[2];
    for (std::size_t j = 0; j < 2; ++j) {
      if (quoted(item[j]))
        parent.fail_at(item[j], path, "must be a number, not a string (write it without quotes)");
      const std::string txt = item[j].IsScalar() ? item[j].Scalar() : std::string();
      Scalar v = 0.0;
      const auto res = std::from_chars(txt.data(), txt.data() + txt.size(), v);
      if (txt.empty() || res.ec != std::errc() || res.ptr != txt.data() + txt.size() || !std::isfinite(v)) {
        parent.fail_at(item[j], path, "'" + txt + "' is not a finite number");
      }
      t[j] = v;
    }
    if (!(t[0] >= 0.0 && t[1] <= s.config.duration_s && t[0] < t[1])) {
      parent.fail_at(item, path, "[" + format_number(t[0]) + ", " + format_number(t[1]) +
                                     "] must satisfy 0 <= t0 < t1 <= duration (" +
                                     format_number(s.config.duration_s) + " s)");
    }
    s.phases.push_back({t[0], t[1]});
  }
}

void read_initial(Node n, InitialState& x0) {
  n.vec3("position", x0.position, closed(-1e5, 1e5));
  n.vec3("velocity", x0.velocity, closed(-1e3, 1e3));
  n.vec3("euler_deg", x0.euler, closed(-180.0, 180.0), kDeg);
  n.vec3("omega", x0.omega_B, closed(-100.0, 100.0));
  n.number("motor_thrust", x0.motor_thrust_N, non_negative(1e4));
  n.done();
}

void read_model(Node n, control::VehicleModel& m, const sim::VehicleParams& v) {
  m.mass_kg = v.mass_kg;  // the controller's model defaults to the true vehicle
  m.gravity = v.gravity > 0 ? v.gravity : kGravity;
  m.aero = v.aero;
  n.number("mass", m.mass_kg, positive(1000.0));
  n.number("gravity", m.gravity, positive(100.0));
  n.number("c_lift", m.aero.c_lift, non_negative(100.0));
  n.number("c_drag", m.aero.c_drag, non_negative(100.0));
  n.done();
}

void read_thrust(Node n, control::ThrustNormalizerParams& t, const sim::VehicleParams& v) {
  t.hover_thrust = v.hover_thrust();  // the paper's scaling factor, "found by hovering" the vehicle
  n.number("hover", t.hover_thrust, {0.0, 1.0, true, true});
  n.number("min", t.min_thrust, closed(0.0, 1.0));
  n.number("max", t.max_thrust, closed(0.0, 1.0));
  if (!(t.min_thrust < t.max_thrust)) n.fail("min must be < max");
  n.done();
}

Scenario read_scenario(const YAML::Node& root, const std::string& file) {
  Node top(root, "", &file);
  if (!root.IsDefined() || root.IsNull()) top.fail("the scenario is empty (expected a mapping of keys)");
  top.require_map();
  Scenario s;
  ClosedLoopConfig& c = s.config;
  top.text("name", s.name);
  top.text("description", s.description);
  long long seed = 1;
  top.integer("seed", seed, 0, std::numeric_limits<long long>::max());
  c.seed = static_cast<std::uint64_t>(seed);
  top.number("duration", c.duration_s, positive(1e6));
  read_rates(top.map("rates"), c.sim.rates);
  read_vehicle(top.map("vehicle"), c.sim.vehicle);
  read_rate_controller(top.map("rate_controller"), c.sim.rate);
  read_sensors(top.map("sensors"), c.sim.sensors);
  read_model(top.map("model"), c.controller.model, c.sim.vehicle);
  read_observer(top.map("observer"), c.controller.observer);
  if (top.has("controller") && !top.yaml()["controller"].IsScalar()) {
    top.fail_at(top.yaml()["controller"], "controller",
                "must be one of stc-sto, stc-only, cascaded-pid, inertial-sto (the STC gains are under 'stc:')");
  }
  top.choice("controller", c.controller_kind,
             {std::pair{"stc-sto", control::ControllerKind::kStcSto}, std::pair{"stc-only", control::ControllerKind::kStcOnly},
              std::pair{"cascaded-pid", control::ControllerKind::kCascadedPid},
              std::pair{"inertial-sto", control::ControllerKind::kInertialSto}});
  read_controller(top.map("stc"), c.controller.controller);
  read_pid(top.map("pid"), c.pid);
  read_thrust(top.map("thrust"), c.controller.normalizer, c.sim.vehicle);
  read_trajectory(top.map("trajectory"), s.trajectory);
  read_initial(top.map("initial"), c.initial);
  read_fault(top.map("fault"), s);
  read_compensation(top.map("compensation"), c.compensation, c.duration_s);
  read_motor_faults(top, s, &file);
  read_phases(top, s);
  Node log = top.map("log");
  log.integer("decimation", c.log_decimation, 1, 1000000);
  log.done();
  top.done();

  // Resolve the defaults that depend on other fields, so that the emitted scenario is explicit.
  const std::unique_ptr<control::Trajectory> traj = s.trajectory.make();
  if (!c.initial.position.allFinite()) c.initial.position = traj->sample(0.0).position;
  if (!std::isfinite(c.initial.motor_thrust_N)) c.initial.motor_thrust_N = c.sim.vehicle.mass_kg * c.sim.vehicle.gravity / 4.0;
  try {
    c.validate();  // the components' own checks (names like sim.vehicle.mass)
    control::FaultTolerantController check(c.controller);
    (void)check;
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(file + ": " + e.what());
  }
  return s;
}

// ---- emission ---------------------------------------------------------------------------------

std::string quoted(const std::string& v) {
  std::string out = "\"";
  for (char ch : v) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (ch == '\n') {
      out += "\\n";
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

class Emitter {
 public:
  void section(const char* name) { os_ << name << ":\n"; }
  void num(const char* key, Scalar v, int indent = 2) { line(key, format_number(v), indent); }
  void vec(const char* key, const Vec3& v, int indent = 2) {
    // Appends rather than operator+ chains: GCC 12 warns falsely (-Wrestrict) on "[" + std::string.
    std::string text = "[";
    text += format_number(v.x());
    text += ", ";
    text += format_number(v.y());
    text += ", ";
    text += format_number(v.z());
    text += "]";
    line(key, text, indent);
  }
  void line(const char* key, const std::string& value, int indent = 2) {
    os_ << std::string(static_cast<std::size_t>(indent), ' ') << key << ": " << value << "\n";
  }
  void raw(const std::string& s) { os_ << s; }
  [[nodiscard]] std::string str() const { return os_.str(); }

 private:
  std::ostringstream os_;
};

const char* fault_type_name(fault::FaultType t) {
  switch (t) {
    case fault::FaultType::kAdditive: return "additive";
    case fault::FaultType::kEffectiveness: return "effectiveness";
    default: return "none";
  }
}
const char* shape_name(FaultShape s) { return s == FaultShape::kGradual ? "gradual" : "abrupt"; }

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    const int col = e.mark.column >= 0 ? e.mark.column + 1 : 0;
    throw ScenarioError(source + ":" + std::to_string(line) + ":" + std::to_string(col) + ": not valid YAML: " + e.msg);
  }
  return read_scenario(root, source);
}

Scenario load_scenario(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ScenarioError(path + ": is a directory, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open the scenario file (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": cannot read the scenario file");
  const std::string text = ss.str();
  if (text.find('\0') != std::string::npos) throw ScenarioError(path + ": is not a text file (contains NUL bytes)");
  return parse_scenario(text, path);
}

std::string emit_scenario(const Scenario& s) {
  const ClosedLoopConfig& c = s.config;
  Emitter e;
  e.raw("# supertwist scenario, fully resolved: every field explicit (units: SI, angles as named).\n");
  e.line("name", quoted(s.name), 0);
  e.line("description", quoted(s.description), 0);
  e.line("seed", std::to_string(c.seed), 0);
  e.num("duration", c.duration_s, 0);
  e.section("rates");
  e.line("physics", std::to_string(c.sim.rates.physics_hz));
  e.line("inner_loop", std::to_string(c.sim.rates.inner_loop_hz));
  e.line("controller", std::to_string(c.sim.rates.controller_hz));
  e.line("mocap", std::to_string(c.sim.rates.mocap_hz));
  const sim::VehicleParams& v = c.sim.vehicle;
  e.section("vehicle");
  e.num("mass", v.mass_kg);
  e.vec("inertia", v.inertia_kgm2.diagonal());
  e.num("arm_length", v.arm_length_m);
  e.num("motor_max_thrust", v.max_thrust_per_motor_N);
  e.num("motor_time_constant", v.motor_time_constant_s);
  e.num("yaw_moment_coefficient", v.yaw_moment_coefficient_m);
  e.num("thrust_model_factor", v.thrust_model_factor);
  e.num("gravity", v.gravity);
  e.num("c_lift", v.aero.c_lift);
  e.num("c_drag", v.aero.c_drag);
  const sim::RateControllerParams& r = c.sim.rate;
  e.section("rate_controller");
  e.vec("p", r.p_gain);
  e.vec("i", r.i_gain);
  e.vec("d", r.d_gain);
  e.vec("ff", r.ff_gain);
  e.vec("k", r.k_gain);
  e.vec("i_limit", r.i_limit);
  e.num("d_cutoff", r.d_cutoff_hz);
  const sim::SensorParams& sn = c.sim.sensors;
  e.section("sensors");
  e.num("position_noise", sn.mocap.position_sigma_m);
  e.num("attitude_noise_deg", sn.mocap.attitude_sigma_rad / kDeg);
  e.num("velocity_noise", sn.mocap.velocity_sigma_mps);
  e.num("latency", sn.mocap.latency_s);
  e.num("gyro_noise", sn.gyro.sigma_radps);
  const control::VehicleModel& m = c.controller.model;
  e.section("model");
  e.num("mass", m.mass_kg);
  e.num("gravity", m.gravity);
  e.num("c_lift", m.aero.c_lift);
  e.num("c_drag", m.aero.c_drag);
  const control::ObserverParams& o = c.controller.observer;
  e.section("observer");
  e.num("alpha", o.alpha);
  e.num("beta", o.beta);
  e.num("v1_limit_ratio", o.v1_limit_ratio);
  e.num("initial_loss", o.initial_loss_N);
  e.line("controller", control::controller_kind_name(c.controller_kind), 0);
  const control::PositionControllerParams& p = c.controller.controller;
  e.section("stc");
  e.vec("lambda", p.lambda);
  e.num("lambda_omega", p.lambda_omega);
  e.vec("k1", p.k1);
  e.vec("k2", p.k2);
  e.num("max_tilt_deg", p.max_tilt_rad / kDeg);
  e.num("min_vertical_accel", p.min_vertical_accel);
  e.num("thrust_min", p.thrust_min_N);
  e.num("thrust_max", p.thrust_max_N);
  e.num("w_limit", p.w_limit);
  e.num("max_body_rate_deg", p.max_body_rate / kDeg);
  const control::CascadedPidParams& pid = c.pid;
  e.section("pid");
  e.vec("pos_p", pid.pos_p);
  e.vec("vel_p", pid.vel_p);
  e.vec("vel_i", pid.vel_i);
  e.vec("vel_d", pid.vel_d);
  e.vec("att_p", pid.att_p);
  e.num("max_vel_xy", pid.max_vel_xy);
  e.num("max_vel_up", pid.max_vel_up);
  e.num("max_vel_down", pid.max_vel_down);
  e.num("max_tilt_deg", pid.max_tilt_rad / kDeg);
  e.num("vel_deriv_cutoff", pid.vel_deriv_cutoff_hz);
  e.num("integral_limit", pid.integral_limit);
  e.num("max_body_rate_deg", pid.max_body_rate / kDeg);
  const control::ThrustNormalizerParams& t = c.controller.normalizer;
  e.section("thrust");
  e.num("hover", t.hover_thrust);
  e.num("min", t.min_thrust);
  e.num("max", t.max_thrust);
  e.section("trajectory");
  const TrajectorySpec& tr = s.trajectory;
  switch (tr.kind) {
    case TrajectoryKind::kCircle:
      e.line("type", "circle");
      e.vec("center", tr.circle.center);
      e.num("radius", tr.circle.radius);
      e.num("angular_rate", tr.circle.angular_rate);
      e.num("phase", tr.circle.phase);
      e.num("yaw", tr.circle.yaw);
      break;
    case TrajectoryKind::kLemniscate:
      e.line("type", "lemniscate");
      e.vec("center", tr.lemniscate.center);
      e.num("half_width", tr.lemniscate.half_width);
      e.num("period", tr.lemniscate.period);
      e.num("yaw", tr.lemniscate.yaw);
      break;
    case TrajectoryKind::kHover:
      e.line("type", "hover");
      e.vec("position", tr.hover_position);
      e.num("yaw", tr.hover_yaw);
      break;
  }
  const InitialState& x0 = c.initial;
  e.section("initial");
  e.vec("position", x0.position);
  e.vec("velocity", x0.velocity);
  e.vec("euler_deg", x0.euler / kDeg);
  e.vec("omega", x0.omega_B);
  e.num("motor_thrust", x0.motor_thrust_N);
  e.section("fault");
  e.line("type", fault_type_name(c.fault.type));
  e.line("shape", shape_name(s.fault_shape));
  e.num("magnitude", c.fault.profile.magnitude);
  e.num("start", c.fault.profile.t_start_s);
  e.num("end", c.fault.profile.t_end_s);
  e.num("ramp", c.fault.profile.ramp_s);
  e.section("compensation");
  e.num("on", c.compensation.t_on_s);
  e.line("off", std::isinf(c.compensation.t_off_s) ? "never" : format_number(c.compensation.t_off_s));
  bool any_motor = false;
  for (std::size_t i = 0; i < 4; ++i) {
    const fault::Profile& mp = c.motor_faults.dk[i];
    if (mp.magnitude == 0.0) continue;
    if (!any_motor) e.section("motor_faults");
    any_motor = true;
    e.raw("  - motor: " + std::to_string(i + 1) + "\n");
    e.num("dk", mp.magnitude, 4);
    e.num("start", mp.t_start_s, 4);
    e.num("end", mp.t_end_s, 4);
    e.num("ramp", mp.ramp_s, 4);
  }
  if (!any_motor) e.line("motor_faults", "[]", 0);
  e.section("phases");
  for (const Phase& ph : s.phases) e.raw("  - [" + format_number(ph.t0) + ", " + format_number(ph.t1) + "]\n");
  e.section("log");
  e.line("decimation", std::to_string(c.log_decimation));
  return e.str();
}

}  // namespace supertwist::experiment
