// Every field of every params table, driven by the tables themselves: an in-range value
// round-trips through the scenario reader and emit_scenario, an out-of-range value is refused by
// the reader at its line and column under its key, and whatever the reader accepts, validate()
// accepts too.
#include "supertwist/math/field_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/experiment/closed_loop.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/record/number_format.hpp"

namespace supertwist::experiment {
namespace {

using fields::Field;
using record::format_number;

enum class Kind { kScalar, kVec3, kInt };

/// One field of a table, with its value in a scenario (written unit; first element of a vector).
struct Row {
  std::string section;
  Field field;
  Kind kind;
  Scalar written;
  std::string type;  ///< The section's "type:" that selects this table ("" if none).
};

class Collect {
 public:
  Collect(std::string section, std::vector<Row>& out, std::string type = "")
      : section_(std::move(section)), out_(out), type_(std::move(type)) {}
  void operator()(const Field& f, const Scalar& v) const { add(f, Kind::kScalar, v); }
  void operator()(const Field& f, const Vec3& v) const { add(f, Kind::kVec3, v.x()); }
  void operator()(const Field& f, const Mat3& m) const { add(f, Kind::kVec3, m(0, 0)); }
  void operator()(const Field& f, const int& v) const {
    out_.push_back({section_, f, Kind::kInt, Scalar(v), type_});
  }
  void operator()(const Field& /*f*/, const bool& /*v*/) const {}  // a switch has no range

 private:
  void add(const Field& f, Kind k, Scalar stored) const {
    out_.push_back({section_, f, k, stored / f.scale, type_});
  }
  std::string section_;
  std::vector<Row>& out_;
  std::string type_;
};

/// Every table the scenario file is made of, walked on the scenario s.
std::vector<Row> rows_of(const Scenario& s) {
  std::vector<Row> rows;
  const ClosedLoopConfig& c = s.config;
  auto add = [&rows](const auto& p) {
    using T = std::decay_t<decltype(p)>;
    T::visit_fields(p, Collect(T::kSection, rows));
  };
  add(c);
  add(c.sim.rates);
  add(c.sim.vehicle);
  add(c.sim.rate);
  add(c.sim.sensors);
  add(c.controller.model);
  add(c.controller.observer);
  control::AdaptiveObserverParams::visit_fields(c.controller.observer.adaptive,
                                                Collect("observer", rows, "design: adaptive"));
  add(c.controller.controller);
  add(c.pid);
  add(c.controller.normalizer);
  add(c.initial);
  ClosedLoopConfig::visit_log_fields(c, Collect(ClosedLoopConfig::kLogSection, rows));
  control::CircleParams::visit_fields(s.trajectory.circle, Collect("trajectory", rows, "circle"));
  control::LemniscateParams::visit_fields(s.trajectory.lemniscate,
                                          Collect("trajectory", rows, "lemniscate"));
  TrajectorySpec::visit_hover_fields(s.trajectory, Collect("trajectory", rows, "hover"));
  return rows;
}

std::string full_key(const Row& r) { return fields::full_key(r.section, r.field.key); }

std::string name_of(const Row& r) {
  return full_key(r) + (r.type.empty() ? "" : " (type " + r.type + ")");
}

const Row& find(const std::vector<Row>& rows, const Row& like) {
  for (const Row& r : rows) {
    if (full_key(r) == full_key(like) && r.type == like.type) return r;
  }
  ADD_FAILURE() << "no row " << name_of(like);
  return rows.front();
}

std::string text_of(const Row& r, Scalar w) {
  return r.kind == Kind::kInt ? std::to_string(static_cast<long long>(w)) : format_number(w);
}

/// The scenario that sets this one field (all three elements of a vector) to the written value w,
/// in block style so that the line and column of the value are known.
std::string yaml_with(const Row& r, Scalar w) {
  const std::string v = text_of(r, w);
  const std::string value = r.kind == Kind::kVec3 ? "[" + v + ", " + v + ", " + v + "]" : v;
  if (r.section.empty()) return std::string(r.field.key) + ": " + value + "\n";
  // The selector of the table: "type: circle" for a trajectory's, "design: adaptive" as written.
  const std::string selector = r.type.find(':') == std::string::npos ? "type: " + r.type : r.type;
  const std::string type = r.type.empty() ? "" : "  " + selector + "\n";
  return r.section + ":\n" + type + "  " + r.field.key + ": " + value + "\n";
}
/// "test.yaml:LINE:COL: key" of the value yaml_with() wrote (its first element for a vector).
std::string where_of(const Row& r) {
  const std::string key = full_key(r) + (r.kind == Kind::kVec3 ? "[0]" : "");
  const std::size_t indent = r.section.empty() ? 0 : 2;
  const std::size_t col =
      indent + std::string(r.field.key).size() + 2 + (r.kind == Kind::kVec3 ? 1 : 0) + 1;
  const int line = r.section.empty() ? 1 : (r.type.empty() ? 2 : 3);
  return "test.yaml:" + std::to_string(line) + ":" + std::to_string(col) + ": " + key + ": ";
}

bool is_located(const std::string& msg) {  // "test.yaml:LINE:COL: "
  int line = 0, col = 0;
  return std::sscanf(msg.c_str(), "test.yaml:%d:%d: ", &line, &col) == 2 && line > 0 && col > 0;
}

/// Values inside the range: near the default, both ends, a quarter of the way.
std::vector<Scalar> inside(const Row& r) {
  const fields::Range& g = r.field.range;
  std::vector<Scalar> c;
  const Scalar d = std::isnan(r.written) ? 0.0 : r.written;
  for (Scalar v : {d * 1.1, d * 0.9, d * 2.0, d * 0.5, d + 1.0, d - 1.0}) c.push_back(v);
  if (std::isfinite(g.lo) && std::isfinite(g.hi)) {
    c.push_back(g.lo + 0.25 * (g.hi - g.lo));
    c.push_back(g.lo + 1e-3 * (g.hi - g.lo));
    c.push_back(g.hi - 1e-3 * (g.hi - g.lo));
  }
  std::vector<Scalar> out;
  for (Scalar v : c) {
    if (r.kind == Kind::kInt) v = std::round(v);
    if (v != d && r.field.accepts_written(v)) out.push_back(v);
  }
  return out;
}

/// Values just outside the range (an open end itself is outside).
std::vector<Scalar> outside(const Row& r) {
  const fields::Range& g = r.field.range;
  std::vector<Scalar> out;
  const Scalar step = r.kind == Kind::kInt ? 1.0 : 0.0;
  if (std::isfinite(g.lo))
    out.push_back(
        g.lo_open ? g.lo : (step > 0 ? g.lo - step : g.lo - 0.01 * std::max(1.0, std::abs(g.lo))));
  if (std::isfinite(g.hi))
    out.push_back(
        g.hi_open ? g.hi : (step > 0 ? g.hi + step : g.hi + 0.01 * std::max(1.0, std::abs(g.hi))));
  return out;
}

/// Values at and next to both ends, on either side.
std::vector<Scalar> at_the_ends(const Row& r) {
  const fields::Range& g = r.field.range;
  std::vector<Scalar> out;
  for (Scalar e : {g.lo, g.hi}) {
    if (!std::isfinite(e)) continue;
    out.push_back(e);
    out.push_back(std::nextafter(e, -fields::kInf));
    out.push_back(std::nextafter(e, fields::kInf));
    if (r.kind == Kind::kInt) {
      out.back() = e + 1;
      out[out.size() - 2] = e - 1;
    }
  }
  return out;
}

const std::vector<Row>& default_rows() {
  static const std::vector<Row> rows = rows_of(parse_scenario("{}", "test.yaml"));
  return rows;
}

TEST(FieldTables, EveryKeyIsStatedOncePerSection) {
  std::set<std::string> keys;
  for (const Row& r : default_rows()) EXPECT_TRUE(keys.insert(name_of(r)).second) << name_of(r);
  // The scenario's numbers outside fault, compensation, motor_faults and phases: 67, plus the
  // trajectory's for type circle (5), lemniscate (4) and hover (2), and the observer's for design
  // adaptive (15; its switches have no range).
  EXPECT_EQ(keys.size(), 67u + 5 + 4 + 2 + 15);
  // The emitted scenario writes each of them, as "key: value" in its section;
  // thrust.calibrate_hover only when on (so that a scenario without it is written as before it
  // existed).
  const std::string yaml =
      emit_scenario(parse_scenario("thrust: {calibrate_hover: 1}\n", "test.yaml"));
  EXPECT_EQ(emit_scenario(parse_scenario("{}", "test.yaml")).find("calibrate_hover"),
            std::string::npos);
  for (const Row& r : default_rows()) {
    if (!r.type.empty() && r.type != "circle") continue;  // the default trajectory is a circle
    const std::string line = (r.section.empty() ? "\n" : "\n  ") + std::string(r.field.key) + ": ";
    EXPECT_NE(yaml.find(line), std::string::npos) << name_of(r);
  }
}

TEST(FieldTables, InRangeValuesRoundTripThroughReadAndEmit) {
  for (const Row& r : default_rows()) {
    int loaded = 0;
    for (Scalar w : inside(r)) {
      const std::string yaml = yaml_with(r, w);
      Scenario s;
      try {
        s = parse_scenario(yaml, "test.yaml");
      } catch (const ScenarioError& e) {
        // Only a rule across fields may refuse an in-range value, and it says where.
        EXPECT_TRUE(is_located(e.what())) << yaml << e.what();
        continue;
      }
      ++loaded;
      const std::vector<Row> rows = rows_of(s);
      const Row& read = find(rows, r);
      EXPECT_EQ(read.written * r.field.scale, w * r.field.scale) << yaml;
      const std::string emitted = emit_scenario(s);
      const Scenario again = parse_scenario(emitted, "emitted.yaml");
      EXPECT_EQ(emit_scenario(again), emitted) << yaml;
      const std::vector<Row> rows_again = rows_of(again);
      EXPECT_EQ(find(rows_again, r).written, read.written) << yaml;
    }
    EXPECT_GT(loaded, 0) << name_of(r) << ": no value other than the default loads";
  }
}

TEST(FieldTables, OutOfRangeValuesAreRefusedAtTheirLineAndColumn) {
  for (const Row& r : default_rows()) {
    const std::vector<Scalar> bad = outside(r);
    EXPECT_FALSE(bad.empty()) << name_of(r) << " has no finite end";
    for (Scalar w : bad) {
      const std::string yaml = yaml_with(r, w);
      try {
        parse_scenario(yaml, "test.yaml");
        ADD_FAILURE() << "accepted:\n" << yaml;
      } catch (const ScenarioError& e) {
        const std::string expect = where_of(r) + text_of(r, w) + " is out of range" +
                                   r.field.allowed(r.kind == Kind::kInt);
        EXPECT_EQ(std::string(e.what()).rfind(expect, 0), 0u)
            << "\n  got: " << e.what() << "\n want: " << expect;
      }
    }
  }
}

TEST(FieldTables, WhatTheReaderAcceptsValidateAccepts) {
  for (const Row& r : default_rows()) {
    for (Scalar w : at_the_ends(r)) {
      const std::string yaml = yaml_with(r, w);
      Scenario s;
      try {
        s = parse_scenario(yaml, "test.yaml");
      } catch (const ScenarioError& e) {
        EXPECT_TRUE(is_located(e.what())) << yaml << e.what();
        continue;
      }
      EXPECT_NO_THROW(s.config.validate()) << yaml;
      EXPECT_NO_THROW(control::FaultTolerantController{s.config.controller}) << yaml;
    }
  }
}

TEST(FieldTables, ValidateNamesTheKeyTheValueInTheUsersUnitAndTheRange) {
  ClosedLoopConfig c;
  c.controller.controller.max_tilt_rad = 95.0 * fields::kDegree;
  try {
    c.validate();
    FAIL();
  } catch (const fields::FieldError& e) {
    EXPECT_EQ(e.key(), "stc.max_tilt_deg");
    EXPECT_STREQ(e.what(), "stc.max_tilt_deg: 95 is out of range (allowed (0, 89.9] deg)");
  }
  ClosedLoopConfig d;
  d.sim.vehicle.inertia_kgm2(2, 2) = -1.0;
  EXPECT_THROW(d.validate(), fields::FieldError);
  try {
    d.validate();
  } catch (const fields::FieldError& e) {
    EXPECT_STREQ(e.what(), "vehicle.inertia[2]: -1 is out of range (allowed [1e-08, 1000] kg m^2)");
  }
}

TEST(FieldTables, ATinyTiltLimitThatLoadsAlsoFlies) {
  // Once refused by the controller only after loading ("controller.max_tilt = 0.00087..."):
  // now it either fails at the loader with line and column, or it flies.
  const Scenario s = parse_scenario("duration: 2\nstc: {max_tilt_deg: 0.05}\n", "test.yaml");
  EXPECT_DOUBLE_EQ(s.config.controller.controller.max_tilt_rad, 0.05 * fields::kDegree);
  const std::unique_ptr<control::Trajectory> traj = s.trajectory.make();
  ClosedLoop loop(s.config, *traj);
  const record::FlightLog log = loop.run();
  EXPECT_EQ(log.rows.size(), 400u);  // 2 s at 200 Hz
  EXPECT_FALSE(log.crashed);
}

TEST(FieldTables, RulesAcrossFieldsAreReportedWhereTheKeyIs) {
  auto error_of = [](const std::string& yaml) {
    try {
      parse_scenario(yaml, "test.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of("stc:\n  thrust_min: 30\n"),
            "test.yaml:2:3: stc: thrust_max (25) must be > thrust_min (30)");
  EXPECT_EQ(error_of("thrust: {min: 0.5, max: 0.4}\n"),
            "test.yaml:1:9: thrust: min (0.5) must be < max (0.4)");
  EXPECT_EQ(error_of("initial:\n  motor_thrust: 8\n"),
            "test.yaml:2:17: initial.motor_thrust: 8 N exceeds vehicle.motor_max_thrust (7 N)");
  // Rules checked by the simulator and the controller when they are built, reported by the loader.
  EXPECT_EQ(error_of("rates: {mocap: 1000}\nsensors: {latency: 0.1}\n"),
            "test.yaml:2:20: sensors.latency: 0.1 s at rates.mocap 1000 Hz holds too many samples "
            "(allowed: latency * rates.mocap below 62)");
  EXPECT_EQ(error_of("stc: {min_vertical_accel: 2}\nmodel: {gravity: 1.5}\n"),
            "test.yaml:1:27: stc.min_vertical_accel: 2 m/s^2 must be < model.gravity (1.5 m/s^2)");
}

}  // namespace
}  // namespace supertwist::experiment
