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

#include "supertwist/experiment/input_file.hpp"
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

using fields::Field;
using fields::Range;
Range closed(Scalar lo, Scalar hi) { return Range::closed(lo, hi); }
Range positive(Scalar hi = kInf) { return Range::positive(hi); }

/// A quoted ('20' or "20") or otherwise non-plain scalar: yaml-cpp tags it "!" (a plain one "?").
/// Where a number, an integer or a boolean is read, such a scalar is a string, and an error.
bool quoted(const YAML::Node& c) { return c.IsScalar() && c.Tag() == "!"; }

/// A YAML node with its key path, the keys read from it, and the file for error messages.
class Node {
 public:
  Node(const YAML::Node& n, std::string path, const std::string* file)
      : n_(n), path_(std::move(path)), file_(file) {}

  [[noreturn]] void fail(const std::string& msg) const { fail_at(n_, path_, msg); }
  [[noreturn]] void fail_at(const YAML::Node& at, const std::string& path,
                            const std::string& msg) const {
    const YAML::Mark m = at.Mark();
    std::string where = *file_;
    if (m.line >= 0) where += ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
    throw ScenarioError(where + ": " + (path.empty() ? std::string("(top level)") : path) + ": " +
                        msg);
  }

  void require_map() const {
    if (!n_.IsMap()) fail("must be a mapping of keys to values");
  }
  [[nodiscard]] bool has(const char* key) const { return n_.IsMap() && n_[key].IsDefined(); }
  [[nodiscard]] std::string sub(const char* key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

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

  /// A number, checked against the field's range and stored times its scale.
  void number(const char* key, Scalar& out, const Field& f) {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return;
    const Scalar v = parse_number(c, sub(key));
    if (!f.accepts_written(v)) fail_at(c, sub(key), f.out_of_range(v));
    out = v * f.scale;
  }
  void number(const char* key, Scalar& out, const Range& r) { number(key, out, Field{key, "", r}); }
  void integer(const char* key, long long& out, long long lo, long long hi, const char* unit = "") {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return;
    if (!c.IsScalar()) fail_at(c, sub(key), "must be an integer");
    if (quoted(c))
      fail_at(c, sub(key), "must be an integer, not a string (write it without quotes)");
    const std::string& s = c.Scalar();
    long long v = 0;
    const char* b = s.data();
    if (!s.empty() && s[0] == '+') ++b;  // YAML allows a leading plus sign
    const auto res = std::from_chars(b, s.data() + s.size(), v);
    const bool digits_only = res.ptr == s.data() + s.size();
    if (!digits_only || (res.ec != std::errc() && res.ec != std::errc::result_out_of_range)) {
      fail_at(c, sub(key), "'" + s + "' is not an integer");
    }
    if (res.ec == std::errc::result_out_of_range || v < lo || v > hi) {
      fail_at(c, sub(key),
              s + " is out of range (allowed [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "]" + (*unit ? std::string(" ") + unit : std::string()) + ")");
    }
    out = v;
  }
  /// An integer field: its range's ends are integers.
  void integer(const char* key, int& out, const Field& f) {
    long long v = out;
    integer(key, v, static_cast<long long>(f.range.lo), static_cast<long long>(f.range.hi), f.unit);
    out = static_cast<int>(v);
  }
  void vec3(const char* key, Vec3& out, const Field& f) {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return;
    if (!c.IsSequence() || c.size() != 3)
      fail_at(c, sub(key), "must be a list of 3 numbers [x, y, z]");
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string p = sub(key) + "[" + std::to_string(i) + "]";
      const Scalar v = parse_number(c[i], p);
      if (!f.accepts_written(v)) fail_at(c[i], p, f.out_of_range(v));
      out(static_cast<int>(i)) = v * f.scale;
    }
  }
  void vec3(const char* key, Vec3& out, const Range& r) { vec3(key, out, Field{key, "", r}); }
  /// A string: UTF-8, at most max_bytes, no control characters but, where multiline, line breaks
  /// and tabs.
  void text(const char* key, std::string& out, std::size_t max_bytes, bool multiline) {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return;
    if (!c.IsScalar()) fail_at(c, sub(key), "must be a string");
    const std::string& v = c.Scalar();
    if (first_invalid_utf8(v) != std::string::npos)
      fail_at(c, sub(key), "is not UTF-8 text (an escape such as \\x or \\u gave invalid bytes)");
    if (v.size() > max_bytes)
      fail_at(c, sub(key),
              "is " + std::to_string(v.size()) + " bytes long (allowed at most " +
                  std::to_string(max_bytes) + ")");
    for (const char ch : v) {
      const auto u = static_cast<unsigned char>(ch);
      if ((u < 0x20 && !(multiline && (ch == '\n' || ch == '\t'))) || u == 0x7f)
        fail_at(c, sub(key),
                std::string("holds a control character") +
                    (multiline ? " (only line breaks and tabs are allowed)" : ""));
    }
    out = v;
  }
  /// A switch: true or false, unquoted.
  void boolean(const char* key, bool& out) {
    YAML::Node c = take(key);
    if (!c.IsDefined() || c.IsNull()) return;
    if (c.IsScalar() && !quoted(c)) {
      const std::string& v = c.Scalar();
      if (v == "true" || v == "True" || v == "TRUE") {
        out = true;
        return;
      }
      if (v == "false" || v == "False" || v == "FALSE") {
        out = false;
        return;
      }
    }
    fail_at(c, sub(key),
            "'" + (c.IsScalar() ? c.Scalar() : std::string("<not a value>")) +
                "' is not true or false");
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
    fail_at(c, sub(key),
            "'" + (c.IsScalar() ? c.Scalar() : std::string("<not a string>")) +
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
      std::transform(l.begin(), l.end(), l.begin(),
                     [](unsigned char ch) { return std::tolower(ch); });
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

/// Reads a struct's fields through its table (visit_fields): each key once, with its range and
/// scale.
class ReadFields {
 public:
  explicit ReadFields(Node& n) : n_(n) {}
  void operator()(const Field& f, Scalar& v) const { n_.number(f.key, v, f); }
  void operator()(const Field& f, Vec3& v) const { n_.vec3(f.key, v, f); }
  void operator()(const Field& f, int& v) const { n_.integer(f.key, v, f); }
  void operator()(const Field& f, bool& v) const { n_.boolean(f.key, v); }
  void operator()(const Field& f, Mat3& m) const {  // a diagonal matrix, written as its diagonal
    Vec3 d = m.diagonal();
    n_.vec3(f.key, d, f);
    m = d.asDiagonal();
  }

 private:
  Node& n_;
};

/// The node a key path ("stc.k1[2]", "vehicle") names in the file, or the deepest one of its
/// parents that is there (an absent key took its default: the error points at its section).
YAML::Node node_at(const YAML::Node& root, const std::string& key) {
  YAML::Node at = root;
  std::size_t i = 0;
  while (i < key.size()) {
    const std::size_t j = key.find_first_of(".[", i);
    const std::string part = key.substr(i, j == std::string::npos ? std::string::npos : j - i);
    const YAML::Node& here = at;
    YAML::Node next;
    if (!part.empty() && here.IsMap()) next = here[part];
    if (!part.empty() && !next.IsDefined()) return at;
    if (!part.empty()) at = next;
    if (j == std::string::npos) break;
    if (key[j] == '[') {
      const std::size_t close = key.find(']', j);
      const std::size_t idx = std::stoul(key.substr(j + 1, close - j - 1));
      if (!at.IsSequence() || idx >= at.size()) return at;
      at = at[idx];
      i = close + 1;
      if (i < key.size() && key[i] == '.') ++i;
    } else {
      i = j + 1;
    }
  }
  return at;
}

/// Runs a struct's validate() (its table and its rules across fields); a fields::FieldError
/// becomes a ScenarioError at the line and column of the key it names.
template <class F>
void checked(const Node& top, F&& validate) {
  try {
    validate();
  } catch (const fields::FieldError& e) {
    top.fail_at(node_at(top.yaml(), e.key()), e.key(), e.problem());
  }
}

/// A section read entirely through its table: T::kSection, every field, no other key,
/// T::validate().
template <class T>
void read_section(Node& top, T& p) {
  Node n = top.map(T::kSection);
  T::visit_fields(p, ReadFields(n));
  n.done();
  checked(top, [&] { p.validate(); });
}

void read_observer(Node& top, control::ObserverParams& o) {
  Node n = top.map(control::ObserverParams::kSection);
  const Field& f1_bar = control::ObserverParams::kFaultRateBound;
  if (n.has(f1_bar.key) && (n.has("alpha") || n.has("beta"))) {
    n.fail_at(n.yaml()[f1_bar.key], n.sub(f1_bar.key),
              "give either f1_bar (Remark 1) or alpha and beta, not both");
  }
  Scalar f1 = -1.0;
  n.number(f1_bar.key, f1, f1_bar);
  if (f1 > 0)
    o = [&] {
      control::ObserverParams d = control::ObserverParams::from_fault_rate_bound(f1);
      d.v1_limit_ratio = o.v1_limit_ratio;
      d.initial_loss_N = o.initial_loss_N;
      return d;
    }();
  control::ObserverParams::visit_fields(o, ReadFields(n));
  n.choice("design", o.design,
           {{"paper", control::ObserverDesign::kPaper},
            {"adaptive", control::ObserverDesign::kAdaptive}});
  if (o.design == control::ObserverDesign::kAdaptive) {
    control::AdaptiveObserverParams::visit_fields(o.adaptive, ReadFields(n));
  } else {
    control::AdaptiveObserverParams::visit_fields(o.adaptive, [&](const Field& f, const auto&) {
      if (n.has(f.key)) {
        n.fail_at(n.yaml()[f.key], n.sub(f.key),
                  "belongs to design: adaptive (this observer is design: paper; add "
                  "observer.design: adaptive)");
      }
    });
  }
  n.done();
  checked(top, [&] { o.validate(); });
}

void read_controller(Node& top, control::PositionControllerParams& c) {
  Node n = top.map(control::PositionControllerParams::kSection);
  const Field& d1_field = control::PositionControllerParams::kDisturbanceRateBound;
  if (n.has(d1_field.key) && (n.has("k1") || n.has("k2"))) {
    n.fail_at(n.yaml()[d1_field.key], n.sub(d1_field.key),
              "give either d1 (Remark 1) or k1 and k2, not both");
  }
  Vec3 d1 = Vec3::Constant(-1.0);
  n.vec3(d1_field.key, d1, d1_field);
  if (d1.x() > 0) c.set_gains_from_d1(d1);
  control::PositionControllerParams::visit_fields(c, ReadFields(n));
  n.done();
  checked(top, [&] { c.validate(); });
}

void read_trajectory(Node& top, TrajectorySpec& t) {
  Node n = top.map(control::CircleParams::kSection);
  n.choice("type", t.kind,
           {std::pair{"circle", TrajectoryKind::kCircle},
            std::pair{"lemniscate", TrajectoryKind::kLemniscate},
            std::pair{"hover", TrajectoryKind::kHover}});
  switch (t.kind) {
    case TrajectoryKind::kCircle:
      control::CircleParams::visit_fields(t.circle, ReadFields(n));
      break;
    case TrajectoryKind::kLemniscate:
      control::LemniscateParams::visit_fields(t.lemniscate, ReadFields(n));
      break;
    case TrajectoryKind::kHover:
      TrajectorySpec::visit_hover_fields(t, ReadFields(n));
      break;
  }
  n.done();
  checked(top, [&] { (void)t.make(); });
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
  n.choice("type", f.type,
           {std::pair{"none", fault::FaultType::kNone},
            std::pair{"additive", fault::FaultType::kAdditive},
            std::pair{"effectiveness", fault::FaultType::kEffectiveness}});
  n.choice("shape", s.fault_shape,
           {std::pair{"abrupt", FaultShape::kAbrupt}, std::pair{"gradual", FaultShape::kGradual}});
  f.profile.magnitude = f.type == fault::FaultType::kEffectiveness
                            ? 0.10
                            : (f.type == fault::FaultType::kNone ? 0.0 : 1.0);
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
  if (!list.IsSequence())
    parent.fail_at(list, "motor_faults", "must be a list of {motor, dk, start, end, ramp}");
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
    if (!seen.insert(motor).second)
      n.fail_at(n.yaml()["motor"], n.sub("motor"),
                "motor " + std::to_string(motor) + " listed twice");
    FaultShape shape = FaultShape::kAbrupt;
    n.choice(
        "shape", shape,
        {std::pair{"abrupt", FaultShape::kAbrupt}, std::pair{"gradual", FaultShape::kGradual}});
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
  if (c.t_off_s < c.t_on_s)
    n.fail("off (" + format_number(c.t_off_s) + ") is before on (" + format_number(c.t_on_s) + ")");
  n.done();
}

void read_phases(Node& parent, Scenario& s) {
  YAML::Node list = parent.take("phases");
  if (!list.IsDefined() || list.IsNull()) {
    // Default: the paper's four phases, clipped to the duration.
    std::vector<Phase> clipped;
    for (const Phase& p : s.phases) {
      if (p.t0 < s.config.duration_s)
        clipped.push_back({p.t0, std::min(p.t1, s.config.duration_s)});
    }
    s.phases = clipped;
    return;
  }
  if (!list.IsSequence() || list.size() == 0)
    parent.fail_at(list, "phases", "must be a non-empty list of [t0, t1] pairs");
  s.phases.clear();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = "phases[" + std::to_string(i) + "]";
    const YAML::Node item = list[i];
    if (!item.IsSequence() || item.size() != 2)
      parent.fail_at(item, path, "must be a pair [t0, t1] in seconds");
    Scalar t[2];
    for (std::size_t j = 0; j < 2; ++j) {
      if (quoted(item[j]))
        parent.fail_at(item[j], path, "must be a number, not a string (write it without quotes)");
      const std::string txt = item[j].IsScalar() ? item[j].Scalar() : std::string();
      Scalar v = 0.0;
      const auto res = std::from_chars(txt.data(), txt.data() + txt.size(), v);
      if (txt.empty() || res.ec != std::errc() || res.ptr != txt.data() + txt.size() ||
          !std::isfinite(v)) {
        parent.fail_at(item[j], path, "'" + txt + "' is not a finite number");
      }
      t[j] = v;
    }
    if (!(t[0] >= 0.0 && t[1] <= s.config.duration_s && t[0] < t[1])) {
      parent.fail_at(item, path,
                     "[" + format_number(t[0]) + ", " + format_number(t[1]) +
                         "] must satisfy 0 <= t0 < t1 <= duration (" +
                         format_number(s.config.duration_s) + " s)");
    }
    s.phases.push_back({t[0], t[1]});
  }
}

// vehicle: its table, and the plant's lift law.
void read_vehicle(Node& top, sim::VehicleParams& v) {
  Node n = top.map(sim::VehicleParams::kSection);
  sim::VehicleParams::visit_fields(v, ReadFields(n));
  n.choice("lift", v.lift,
           {std::pair{"paper", sim::LiftLaw::kPaper},
            std::pair{"horizontal", sim::LiftLaw::kHorizontal}});
  n.done();
  checked(top, [&] { v.validate(); });
}

// wind: {mean, turbulence: none | light | moderate | severe | {sigma, length}, gust: {...}}.
void read_wind(Node& top, sim::WindParams& w, Scalar duration) {
  Node n = top.map(sim::WindParams::kSection);
  sim::WindParams::visit_fields(w, ReadFields(n));
  const YAML::Node turb = n.yaml()["turbulence"];
  if (turb.IsDefined() && turb.IsMap()) {
    Node t = n.map("turbulence");
    if (!t.has("sigma") || !t.has("length")) {
      t.fail("an explicit turbulence needs both sigma: [u, v, w] (m/s) and length: [u, v, w] (m)");
    }
    w.turbulence.level = sim::TurbulenceLevel::kExplicit;
    sim::TurbulenceParams::visit_fields(w.turbulence, ReadFields(t));
    t.done();
  } else {
    n.choice("turbulence", w.turbulence.level,
             {std::pair{"none", sim::TurbulenceLevel::kNone},
              std::pair{"light", sim::TurbulenceLevel::kLight},
              std::pair{"moderate", sim::TurbulenceLevel::kModerate},
              std::pair{"severe", sim::TurbulenceLevel::kSevere}});
  }
  Node g = n.map("gust");
  sim::GustParams::visit_fields(w.gust, ReadFields(g));
  if (w.gust.start_s > duration) {
    g.fail_at(g.yaml()["start"], g.sub("start"),
              format_number(w.gust.start_s) + " is after the end of the flight (duration " +
                  format_number(duration) + " s)");
  }
  g.done();
  n.done();
  checked(top, [&] { w.validate(); });
}

// The controller's model defaults to the true vehicle.
void read_model(Node& top, control::VehicleModel& m, const sim::VehicleParams& v) {
  m.mass_kg = v.mass_kg;
  m.gravity = v.gravity > 0 ? v.gravity : kGravity;
  m.aero = v.aero;
  read_section(top, m);
}

// The hover thrust defaults to the paper's scaling factor, "found by hovering" the vehicle.
void read_thrust(Node& top, control::ThrustNormalizerParams& t, const sim::VehicleParams& v) {
  t.hover_thrust = v.hover_thrust();
  const control::ThrustNormalizerParams defaults;
  Field hover;
  control::ThrustNormalizerParams::visit_fields(defaults, [&](const Field& f, const auto&) {
    if (std::string(f.key) == "hover") hover = f;
  });
  // Not given: it comes from the vehicle, and a vehicle that gives no valid one is the error.
  if (!top.map(control::ThrustNormalizerParams::kSection).has("hover") &&
      !hover.accepts_stored(t.hover_thrust)) {
    top.fail_at(top.has("vehicle") ? top.yaml()["vehicle"] : top.yaml(), "vehicle",
                "its hover thrust mass * gravity / (4 motor_max_thrust) = " +
                    format_number(t.hover_thrust) + " is out of range" + hover.allowed() +
                    " (give thrust.hover, or a vehicle that needs thrust to hover)");
  }
  read_section(top, t);
}

Scenario read_scenario(const YAML::Node& root, const std::string& file) {
  Node top(root, "", &file);
  if (!root.IsDefined() || root.IsNull())
    top.fail("the scenario is empty (expected a mapping of keys)");
  top.require_map();
  Scenario s;
  ClosedLoopConfig& c = s.config;
  top.text("name", s.name, kMaxNameBytes, false);
  if (const std::string why = name_problem(s.name); !why.empty())
    top.fail_at(top.yaml()["name"], "name", why);
  top.text("description", s.description, std::size_t{64} * 1024, true);
  long long seed = 1;
  top.integer("seed", seed, 0, std::numeric_limits<long long>::max());
  c.seed = static_cast<std::uint64_t>(seed);
  ClosedLoopConfig::visit_fields(c, ReadFields(top));
  read_section(top, c.sim.rates);
  read_vehicle(top, c.sim.vehicle);
  read_section(top, c.sim.rate);
  read_section(top, c.sim.sensors);
  read_model(top, c.controller.model, c.sim.vehicle);
  read_observer(top, c.controller.observer);
  if (top.has("controller") && !top.yaml()["controller"].IsScalar()) {
    top.fail_at(top.yaml()["controller"], "controller",
                "must be one of stc-sto, stc-only, cascaded-pid, inertial-sto (the STC gains are "
                "under 'stc:')");
  }
  top.choice("controller", c.controller_kind,
             {std::pair{"stc-sto", control::ControllerKind::kStcSto},
              std::pair{"stc-only", control::ControllerKind::kStcOnly},
              std::pair{"cascaded-pid", control::ControllerKind::kCascadedPid},
              std::pair{"inertial-sto", control::ControllerKind::kInertialSto}});
  if (top.has("setpoint") && !top.yaml()["setpoint"].IsScalar()) {
    top.fail_at(top.yaml()["setpoint"], "setpoint",
                "must be rates or attitude (the attitude controller's gains are under "
                "'attitude_controller:')");
  }
  top.choice("setpoint", c.setpoint,
             {std::pair{"rates", SetpointInterface::kRates},
              std::pair{"attitude", SetpointInterface::kAttitude}});
  top.boolean("predict", c.predict);
  read_section(top, c.sim.attitude);
  read_controller(top, c.controller.controller);
  read_section(top, c.pid);
  read_thrust(top, c.controller.normalizer, c.sim.vehicle);
  read_trajectory(top, s.trajectory);
  read_section(top, c.initial);
  read_fault(top.map("fault"), s);
  read_compensation(top.map("compensation"), c.compensation, c.duration_s);
  read_motor_faults(top, s, &file);
  read_phases(top, s);
  read_wind(top, c.sim.wind, c.duration_s);
  read_section(top, c.sim.ground);
  read_section(top, c.sim.battery);
  read_section(top, c.alarm);
  read_section(top, c.failsafe);
  Node log = top.map(ClosedLoopConfig::kLogSection);
  ClosedLoopConfig::visit_log_fields(c, ReadFields(log));
  log.done();
  top.done();

  // Resolve the defaults that depend on other fields, so that the emitted scenario is explicit.
  const std::unique_ptr<control::Trajectory> traj = s.trajectory.make();
  if (!c.initial.position.allFinite()) c.initial.position = traj->sample(0.0).position;
  if (!std::isfinite(c.initial.motor_thrust_N))
    c.initial.motor_thrust_N = c.sim.vehicle.mass_kg * c.sim.vehicle.gravity / 4.0;
  checked(top, [&] {
    try {
      c.validate();  // every part's table and rules, and those across parts
      control::FaultTolerantController check(c.controller);
      (void)check;
    } catch (const fields::FieldError&) {
      throw;
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(file + ": " + e.what());
    }
  });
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
  void section(const char* name, int indent = 0) {
    os_ << std::string(static_cast<std::size_t>(indent), ' ') << name << ":\n";
  }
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

/// Writes a struct's fields through its table, in its order, each in the unit its key names.
class EmitFields {
 public:
  explicit EmitFields(Emitter& e, int indent = 2) : e_(e), indent_(indent) {}
  void operator()(const Field& f, const Scalar& v) const { e_.num(f.key, v / f.scale, indent_); }
  void operator()(const Field& f, const Vec3& v) const { e_.vec(f.key, v / f.scale, indent_); }
  void operator()(const Field& f, const int& v) const {
    e_.line(f.key, std::to_string(v), indent_);
  }
  void operator()(const Field& f, const bool& v) const {
    e_.line(f.key, v ? "true" : "false", indent_);
  }
  void operator()(const Field& f, const Mat3& m) const {
    e_.vec(f.key, m.diagonal() / f.scale, indent_);
  }

 private:
  Emitter& e_;
  int indent_;
};

/// A section written entirely through its table.
template <class T>
void emit_section(Emitter& e, const T& p) {
  e.section(T::kSection);
  T::visit_fields(p, EmitFields(e));
}

const char* fault_type_name(fault::FaultType t) {
  switch (t) {
    case fault::FaultType::kAdditive:
      return "additive";
    case fault::FaultType::kEffectiveness:
      return "effectiveness";
    default:
      return "none";
  }
}
const char* shape_name(FaultShape s) { return s == FaultShape::kGradual ? "gradual" : "abrupt"; }

}  // namespace

std::string name_problem(const std::string& name) {
  if (name.empty()) return "must not be empty (it names the results' folder)";
  if (name.size() > kMaxNameBytes)
    return "is " + std::to_string(name.size()) + " bytes long (allowed at most " +
           std::to_string(kMaxNameBytes) + ")";
  if (first_invalid_utf8(name) != std::string::npos) return "is not UTF-8 text";
  if (name[0] == '.') return "'" + name + "' must not start with '.' (it names a folder)";
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f) return "holds a control character";
    if (ch == '/' || ch == '\\')
      return "'" + name +
             "' must not hold '/' or '\\' (it names a folder: " + "letters, digits, '_', '-', '.')";
  }
  return "";
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  return read_scenario(load_strict_yaml(yaml_text, source), source);
}

Scenario parse_scenario(const YAML::Node& root, const std::string& source) {
  return read_scenario(root, source);
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(read_input_file(path, "scenario file"), path);
}

std::string emit_scenario(const Scenario& s, bool every_section) {
  const ClosedLoopConfig& c = s.config;
  Emitter e;
  e.raw(
      "# supertwist scenario, fully resolved: every field explicit (units: SI, angles as "
      "named).\n");
  e.line("name", quoted(s.name), 0);
  e.line("description", quoted(s.description), 0);
  e.line("seed", std::to_string(c.seed), 0);
  ClosedLoopConfig::visit_fields(c, EmitFields(e, 0));
  emit_section(e, c.sim.rates);
  emit_section(e, c.sim.vehicle);
  // vehicle.lift, ground, battery, alarm, failsafe and wind are written only when not the default:
  // a scenario without them emits as it always has.
  if (every_section || c.sim.vehicle.lift != sim::LiftLaw::kPaper)
    e.line("lift", sim::lift_law_name(c.sim.vehicle.lift));
  emit_section(e, c.sim.rate);
  emit_section(e, c.sim.sensors);
  emit_section(e, c.controller.model);
  emit_section(e, c.controller.observer);
  if (c.controller.observer.design == control::ObserverDesign::kAdaptive) {
    e.line("design", control::observer_design_name(c.controller.observer.design));
    control::AdaptiveObserverParams::visit_fields(c.controller.observer.adaptive, EmitFields(e));
  }
  e.line("controller", control::controller_kind_name(c.controller_kind), 0);
  // setpoint and attitude_controller are written only when not the defaults: a scenario without
  // them emits as it always has.
  if (every_section || c.setpoint != SetpointInterface::kRates)
    e.line("setpoint", setpoint_interface_name(c.setpoint), 0);
  if (every_section || c.predict) e.line("predict", c.predict ? "true" : "false", 0);
  if (every_section || !fields::same_fields(c.sim.attitude, sim::AttitudeControllerParams{}))
    emit_section(e, c.sim.attitude);
  emit_section(e, c.controller.controller);
  emit_section(e, c.pid);
  // thrust.calibrate_hover is written only when on: a scenario without it emits as it always has.
  e.section(control::ThrustNormalizerParams::kSection);
  const EmitFields emit_thrust(e);
  control::ThrustNormalizerParams::visit_fields(
      c.controller.normalizer, [&](const Field& f, const Scalar& v) {
        if (&v == &c.controller.normalizer.calibrate_hover_s && v == 0.0 && !every_section) return;
        emit_thrust(f, v);
      });
  e.section(control::CircleParams::kSection);
  const TrajectorySpec& tr = s.trajectory;
  switch (tr.kind) {
    case TrajectoryKind::kCircle:
      e.line("type", "circle");
      control::CircleParams::visit_fields(tr.circle, EmitFields(e));
      break;
    case TrajectoryKind::kLemniscate:
      e.line("type", "lemniscate");
      control::LemniscateParams::visit_fields(tr.lemniscate, EmitFields(e));
      break;
    case TrajectoryKind::kHover:
      e.line("type", "hover");
      TrajectorySpec::visit_hover_fields(tr, EmitFields(e));
      break;
  }
  emit_section(e, c.initial);
  e.section("fault");
  e.line("type", fault_type_name(c.fault.type));
  e.line("shape", shape_name(s.fault_shape));
  e.num("magnitude", c.fault.profile.magnitude);
  e.num("start", c.fault.profile.t_start_s);
  e.num("end", c.fault.profile.t_end_s);
  e.num("ramp", c.fault.profile.ramp_s);
  e.section("compensation");
  e.num("on", c.compensation.t_on_s);
  e.line("off",
         std::isinf(c.compensation.t_off_s) ? "never" : format_number(c.compensation.t_off_s));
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
  for (const Phase& ph : s.phases)
    e.raw("  - [" + format_number(ph.t0) + ", " + format_number(ph.t1) + "]\n");
  e.section(ClosedLoopConfig::kLogSection);
  ClosedLoopConfig::visit_log_fields(c, EmitFields(e));
  if (const sim::GroundParams g0; every_section || c.sim.ground.height_m != g0.height_m ||
                                  c.sim.ground.max_landing_speed_mps != g0.max_landing_speed_mps ||
                                  c.sim.ground.max_landing_tilt_rad != g0.max_landing_tilt_rad) {
    emit_section(e, c.sim.ground);
  }
  if (every_section || c.sim.battery.enabled) emit_section(e, c.sim.battery);
  if (every_section || !fields::same_fields(c.alarm, control::AlarmParams{}))
    emit_section(e, c.alarm);
  if (every_section || !fields::same_fields(c.failsafe, control::FailsafeParams{}))
    emit_section(e, c.failsafe);
  if (every_section || c.sim.wind.any()) {
    const sim::WindParams& w = c.sim.wind;
    e.section(sim::WindParams::kSection);
    sim::WindParams::visit_fields(w, EmitFields(e));
    if (w.turbulence.level == sim::TurbulenceLevel::kExplicit) {
      e.section("turbulence", 2);
      sim::TurbulenceParams::visit_fields(w.turbulence, EmitFields(e, 4));
    } else {
      e.line("turbulence", sim::turbulence_level_name(w.turbulence.level));
    }
    if (every_section || w.gust.amplitude_mps > 0.0) {
      e.section("gust", 2);
      sim::GustParams::visit_fields(w.gust, EmitFields(e, 4));
    }
  }
  return e.str();
}

}  // namespace supertwist::experiment
