// Python bindings of the experiment layer: scenarios (the same parser and messages as the CLI),
// override merging, one simulated flight, its summary (the very JSON text summary.json holds) and
// its result files.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "bindings.hpp"
#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/summary.hpp"
#include "supertwist/record/log_csv.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace supertwist::python {

namespace {

namespace ex = supertwist::experiment;

/// A scenario with the name of where it came from (for messages and repr).
struct BoundScenario {
  ex::Scenario scenario;
  std::string source;
};

/// One finished flight: its scenario, log and summary.
struct BoundRun {
  BoundScenario scenario;
  ex::RunResult result;
};

// ---- YAML -> Python objects (for Scenario.as_dict) ------------------------------------------
// Quoted scalars stay strings; plain ones become None, bool, int or float when they read as such.
py::object scalar_to_py(const YAML::Node& n) {
  const std::string& v = n.Scalar();
  if (n.Tag() == "!") return py::str(v);  // quoted in the source
  if (v == "~" || v == "null" || v == "Null" || v == "NULL" || v.empty()) return py::none();
  if (v == "true" || v == "True" || v == "TRUE") return py::bool_(true);
  if (v == "false" || v == "False" || v == "FALSE") return py::bool_(false);
  const char* b = v.data();
  const char* e = b + v.size();
  long long i = 0;
  if (auto [p, ec] = std::from_chars(b, e, i); ec == std::errc() && p == e) return py::int_(i);
  double d = 0.0;
  if (auto [p, ec] = std::from_chars(b, e, d); ec == std::errc() && p == e) return py::float_(d);
  if (v == ".inf" || v == "+.inf") return py::float_(std::numeric_limits<double>::infinity());
  if (v == "-.inf") return py::float_(-std::numeric_limits<double>::infinity());
  return py::str(v);
}

py::object yaml_to_py(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      py::dict d;
      for (const auto& kv : n) d[py::str(kv.first.Scalar())] = yaml_to_py(kv.second);
      return d;
    }
    case YAML::NodeType::Sequence: {
      py::list l;
      for (const auto& item : n) l.append(yaml_to_py(item));
      return l;
    }
    case YAML::NodeType::Scalar:
      return scalar_to_py(n);
    default:
      return py::none();
  }
}

// ---- Overrides ----------------------------------------------------------------------------------
// Deep merge: a mapping merges key by key, anything else replaces the base's value.
void merge_into(YAML::Node base, const YAML::Node& over) {
  for (const auto& kv : over) {
    const std::string key = kv.first.Scalar();
    if (kv.second.IsMap() && base[key].IsMap()) {
      merge_into(base[key], kv.second);
    } else {
      base[key] = kv.second;
    }
  }
}

std::string merge_yaml(const std::string& base_text, const std::string& overrides_text) {
  YAML::Node base = YAML::Load(base_text);
  const YAML::Node over = YAML::Load(overrides_text);
  if (!over.IsDefined() || over.IsNull()) return base_text;
  if (!over.IsMap()) throw py::value_error("overrides must be a mapping of scenario keys");
  if (!base.IsDefined() || base.IsNull()) base = YAML::Node(YAML::NodeType::Map);
  if (!base.IsMap()) return base_text;  // not a scenario: let the parser report it
  merge_into(base, over);
  YAML::Emitter out;
  out << base;
  return std::string(out.c_str()) + "\n";
}

py::array_t<double> log_array(const record::FlightLog& log) {
  constexpr std::size_t n_cols = record::LogRow::kColumnCount;
  py::array_t<double> a({log.rows.size(), n_cols});
  if (!log.rows.empty())
    std::memcpy(a.mutable_data(), log.rows.data(), log.rows.size() * sizeof(record::LogRow));
  return a;
}

}  // namespace

void bind_experiment(py::module_& m) {
  py::register_exception<ex::ScenarioError>(m, "ScenarioError", PyExc_ValueError).doc() =
      "A bad scenario (ValueError). str(e) is exactly the C++ ScenarioError message the CLI\n"
      "prints after 'supertwist: error: ': \"FILE:LINE:COL: key.path: problem (allowed ...)\".";
  py::register_exception<ex::OutputError>(m, "OutputError", PyExc_OSError).doc() =
      "Results could not be written (OSError); the message names the path and the OS error.";

  py::class_<BoundScenario>(
      m, "Scenario",
      "A validated, fully resolved scenario: everything one simulated flight needs (vehicle,\n"
      "aerodynamics, gains, trajectory, faults and their schedule, sensors, rates, duration, "
      "seed,\n"
      "reporting phases). Create it with load_scenario(), parse_scenario() or paper_scenario().")
      .def_property_readonly(
          "name", [](const BoundScenario& s) { return s.scenario.name; }, "Scenario name.")
      .def_property_readonly(
          "description", [](const BoundScenario& s) { return s.scenario.description; },
          "Free-text description.")
      .def_property_readonly(
          "source", [](const BoundScenario& s) { return s.source; },
          "Where it came from (a path, '<dict>', '<string>', or 'scenarios/paper/NAME.yaml').")
      .def_property_readonly(
          "duration", [](const BoundScenario& s) { return s.scenario.config.duration_s; },
          "Flight duration [s].")
      .def_property_readonly(
          "yaml", [](const BoundScenario& s) { return ex::emit_scenario(s.scenario); },
          "The fully resolved scenario as YAML text (what the CLI writes to scenario.yaml).")
      .def(
          "as_dict",
          [](const BoundScenario& s) {
            return yaml_to_py(YAML::Load(ex::emit_scenario(s.scenario)));
          },
          "The resolved scenario as nested dicts/lists/numbers (units as in the YAML: SI, angles "
          "in\n"
          "the unit their key names, e.g. euler_deg [deg]).")
      .def("__repr__", [](const BoundScenario& s) {
        return "<supertwist.Scenario '" + s.scenario.name + "' from " + s.source + ", " +
               py::repr(py::float_(s.scenario.config.duration_s)).cast<std::string>() + " s>";
      });

  m.def(
      "load_scenario",
      [](const std::string& path) {
        return BoundScenario{ex::load_scenario(path), path};
      },
      "path"_a,
      "Reads and validates a scenario file exactly as `supertwist run` does.\n\n"
      "Args:\n"
      "    path: YAML file.\n"
      "Returns:\n"
      "    Scenario (resolved; .yaml, .as_dict()).\n"
      "Raises:\n"
      "    ScenarioError: with the CLI's message (file, line, column, key path, allowed range).");
  m.def(
      "parse_scenario",
      [](const std::string& text, const std::string& source) {
        return BoundScenario{ex::parse_scenario(text, source), source};
      },
      "text"_a, "source"_a = "<string>",
      "Parses and validates scenario YAML text; `source` names it in error messages.\n\n"
      "Raises:\n"
      "    ScenarioError: as load_scenario().");
  m.def(
      "paper_scenario",
      [](const std::string& name) {
        const std::string source = "scenarios/paper/" + name + ".yaml";
        return BoundScenario{ex::parse_scenario(ex::embedded_scenario_text(name), source), source};
      },
      "name"_a,
      "A scenario shipped with supertwist (embedded in the library), e.g. 'abrupt_additive'; see\n"
      "paper_scenario_names().");
  m.def("paper_scenario_names", &ex::paper_scenario_names,
        "Names of the paper's shipped scenarios, in Table I order (embedded in the library).");
  m.def("_merge_yaml", &merge_yaml, "base_text"_a, "overrides_text"_a,
        "Deep-merges a YAML mapping of overrides into scenario YAML text and re-emits it "
        "(internal).");
  m.def(
      "_yaml_to_py", [](const std::string& text) { return yaml_to_py(YAML::Load(text)); }, "text"_a,
      "YAML text -> nested Python objects (internal; used for scenario.yaml of a results "
      "directory).");

  py::class_<BoundRun>(
      m, "_Run",
      "One simulated flight (internal; wrapped by supertwist.Results): the scenario, the log rows\n"
      "and the summary, as the C++ runner produced them.")
      .def_property_readonly(
          "scenario", [](const BoundRun& r) { return r.scenario; }, "The Scenario flown.")
      .def_property_readonly(
          "log", [](const BoundRun& r) { return log_array(r.result.log); },
          "The log as an (N, 34) float64 array, columns in LOG_COLUMNS order (SI units).")
      .def(
          "summary_json",
          [](const BoundRun& r, bool with_timing) {
            return ex::summary_json(r.result.summary, with_timing);
          },
          "with_timing"_a = true,
          "summary.json text, exactly as the CLI writes it (with_timing=False: without the "
          "wall-clock\n"
          "'timing' block, like `supertwist run --no-timing`).")
      .def(
          "log_csv", [](const BoundRun& r) { return record::log_csv(r.result.log); },
          "log.csv text, exactly as the CLI writes it.")
      .def(
          "write",
          [](const BoundRun& r, const std::string& dir, bool with_timing) {
            ex::ensure_directory(dir);
            ex::write_run_results(dir, r.scenario.scenario, r.result.log, r.result.summary,
                                  with_timing);
          },
          "dir"_a, "with_timing"_a = true,
          "Writes DIR/log.csv, DIR/scenario.yaml and DIR/summary.json atomically, as `supertwist "
          "run`.")
      .def_property_readonly(
          "crashed", [](const BoundRun& r) { return r.result.log.crashed; },
          "Whether the vehicle crashed.");

  m.def(
      "_run",
      [](const BoundScenario& s) {
        BoundRun r{s, {}};
        {
          py::gil_scoped_release release;  // a flight touches no Python object
          r.result = ex::run_scenario(s.scenario);
        }
        return r;
      },
      "scenario"_a, "Flies a Scenario in the simulator (internal; use supertwist.run()).");

  py::list columns;
  for (std::string_view c : record::LogRow::kColumns) columns.append(py::str(std::string(c)));
  m.attr("LOG_COLUMNS") = py::tuple(columns);
}

}  // namespace supertwist::python
