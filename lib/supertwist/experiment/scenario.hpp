// A scenario: everything one simulated flight needs (vehicle, aerodynamics, observer and
// controller gains, trajectory, faults and their schedule, sensors, rates, duration, seed and the
// phases to report), loaded strictly from YAML. Every field has the paper's value (or
// docs/design.md's assumed vehicle) as its default, so a file only states what differs.
//
// Strictness: strict YAML (one document, each key once, no tags: input_file.hpp), an unknown key,
// a wrong type, a non-finite or out-of-range value, or inconsistent fields (a controller rate that
// does not divide the physics rate, phases outside the duration, ...) raise ScenarioError whose
// message names the file, line, column, key path and allowed range.
//
// The schema, its units and defaults are listed in README.md ("Writing a scenario");
// emit_scenario() writes the fully resolved scenario, which loads back to the same scenario byte
// for byte.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "supertwist/control/reference/trajectory.hpp"
#include "supertwist/experiment/closed_loop.hpp"
#include "supertwist/math/field_table.hpp"

namespace YAML {
class Node;
}

namespace supertwist::experiment {

/// A bad scenario: what() is "FILE:LINE:COL: key.path: problem (allowed ...)".
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class TrajectoryKind { kHover, kCircle, kLemniscate };

struct TrajectorySpec {
  TrajectoryKind kind = TrajectoryKind::kCircle;
  control::CircleParams circle;  ///< Paper: r = 1 m, w = 0.5 rad/s, centre [0, 0, 1.5] m.
  control::LemniscateParams lemniscate;
  Vec3 hover_position{0.0, 0.0, 1.5};  ///< [m]
  Scalar hover_yaw = 0.0;              ///< [rad]
  [[nodiscard]] std::unique_ptr<control::Trajectory> make() const;

  /// The fields of "type: hover" (circle and lemniscate have their params' tables).
  template <class Self, class V>
  static void visit_hover_fields(Self& t, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"position", "m", Range::closed(-1e5, 1e5)}, t.hover_position);
    v(Field{"yaw", "rad", Range::closed(-10.0, 10.0)}, t.hover_yaw);
  }
};

/// A reporting interval [t0, t1) [s].
struct Phase {
  Scalar t0 = 0.0;
  Scalar t1 = 0.0;
};

enum class FaultShape { kAbrupt, kGradual };

struct Scenario {
  std::string name = "scenario";
  std::string description;
  ClosedLoopConfig config;  ///< Plant, inner loop, sensors, controller, faults, seed.
  FaultShape fault_shape = FaultShape::kAbrupt;
  TrajectorySpec trajectory;
  std::vector<Phase> phases{{0, 15}, {15, 30}, {30, 45}, {45, 60}};  ///< Paper's Table I phases.
};

/// The longest scenario or campaign name [bytes].
inline constexpr std::size_t kMaxNameBytes = 100;
/// Why `name` cannot name a scenario (it names the results' folder under compare and paper, and is
/// written into summary.json): empty, longer than kMaxNameBytes, not UTF-8, a control character,
/// a '/' or a backslash, or a leading '.'. Empty if it can.
std::string name_problem(const std::string& name);

/// Parses YAML text; `source` names it in error messages (a path, or "<string>").
Scenario parse_scenario(const std::string& yaml_text, const std::string& source);
/// The same from a YAML tree already loaded (and checked as load_strict_yaml checks a text). Its
/// error messages give a node's line and column only if the tree was loaded from text (a copy
/// made by YAML::Clone says 1:1 everywhere).
Scenario parse_scenario(const YAML::Node& root, const std::string& source);
/// Reads and parses a file; a missing, unreadable, empty or non-text file is a ScenarioError too,
/// and so is anything but a regular file of at most 1 MiB of UTF-8 (input_file.hpp).
Scenario load_scenario(const std::string& path);
/// The fully resolved scenario as YAML: every field, in a fixed order, numbers in shortest
/// round-trip form. parse_scenario(emit_scenario(s)) reproduces s exactly. The optional sections
/// (vehicle.lift, thrust.calibrate_hover, ground, battery, wind) are written only when not at their
/// defaults, unless every_section (campaigns: a parameter may then name their fields).
std::string emit_scenario(const Scenario& s, bool every_section = false);

/// Names of the scenarios shipped in scenarios/paper/ and embedded in the binary, in Table I order.
const std::vector<std::string>& paper_scenario_names();
/// The embedded YAML text of a shipped scenario (e.g. "abrupt_additive", "nominal").
const std::string& embedded_scenario_text(const std::string& name);

}  // namespace supertwist::experiment
