#include "supertwist/experiment/campaign.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <type_traits>

#include "supertwist/experiment/input_file.hpp"
#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/record/number_format.hpp"
#include "supertwist/sim/random.hpp"

namespace supertwist::experiment {

using record::format_number;

namespace {

[[noreturn]] void fail(const std::string& source, const YAML::Node& at, const std::string& path,
                       const std::string& msg) {
  const YAML::Mark m = at.Mark();
  std::string where = source;
  if (m.line >= 0) where += ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  throw ScenarioError(where + ": " + path + ": " + msg);
}

/// A quoted scalar ('20', "20"): yaml-cpp tags it "!", a plain one "?".
bool quoted(const YAML::Node& n) { return n.IsScalar() && n.Tag() == "!"; }

double number(const std::string& source, const YAML::Node& n, const std::string& path) {
  if (quoted(n)) fail(source, n, path, "must be a number, not a string (write it without quotes)");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) fail(source, n, path, "must be finite");
    return v;
  } catch (const YAML::Exception&) {
    fail(source, n, path, "must be a number");
  }
}

/// The node as YAML text that keeps quoted scalars quoted (yaml-cpp's emitter writes the string
/// "20" as the plain 20, which would then read back as a number).
void emit_keeping_quotes(YAML::Emitter& em, const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map:
      em << YAML::BeginMap;
      for (const auto& kv : n) {
        em << YAML::Key;
        emit_keeping_quotes(em, kv.first);
        em << YAML::Value;
        emit_keeping_quotes(em, kv.second);
      }
      em << YAML::EndMap;
      break;
    case YAML::NodeType::Sequence:
      em << YAML::BeginSeq;
      for (const YAML::Node& c : n) emit_keeping_quotes(em, c);
      em << YAML::EndSeq;
      break;
    case YAML::NodeType::Scalar:
      if (quoted(n)) em << YAML::DoubleQuoted;
      em << n.Scalar();
      break;
    default:
      em << YAML::Null;
      break;
  }
}

/// A resolved scenario field that holds a number (written plain, and parses as one).
bool numeric_field(const YAML::Node& target) {
  if (!target.IsScalar() || quoted(target)) return false;
  const std::string& v = target.Scalar();
  char* end = nullptr;
  std::strtod(v.c_str(), &end);
  return !v.empty() && end == v.c_str() + v.size();
}

/// A mapping as one line of flow YAML ("{type: lemniscate, period: 16}"), quotes kept.
std::string flow_text(const YAML::Node& n) {
  YAML::Emitter em;
  em << YAML::Flow;
  emit_keeping_quotes(em, n);
  return em.c_str();
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// One step of a parameter path: a key, and the list element [index] under it (-1: none).
struct PathStep {
  std::string key;
  long index = -1;
};

/// The steps of a parameter path ("vehicle.inertia[2]"): keys of letters, digits and '_' joined
/// by '.', each with at most one list index (decimal, no leading zero, below 10^9). Throws
/// std::invalid_argument saying what is wrong.
std::vector<PathStep> parse_path(const std::string& path) {
  const std::string form =
      " (keys of letters, digits and '_' joined by '.', a list element as key[i])";
  std::vector<PathStep> steps;
  std::size_t i = 0;
  for (;;) {
    PathStep st;
    while (i < path.size() &&
           (std::isalnum(static_cast<unsigned char>(path[i])) != 0 || path[i] == '_')) {
      st.key += path[i++];
    }
    if (st.key.empty()) throw std::invalid_argument("'" + path + "' is not a scenario path" + form);
    if (i < path.size() && path[i] == '[') {
      const std::size_t close = path.find(']', i);
      const std::string digits =
          close == std::string::npos ? std::string() : path.substr(i + 1, close - i - 1);
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos ||
          (digits.size() > 1 && digits[0] == '0')) {
        throw std::invalid_argument("'" + path + "' is not a scenario path" + form);
      }
      if (digits.size() > 9) {
        std::string msg = "index ";
        msg += digits;
        msg += " of '" + st.key + "' is out of range";
        throw std::invalid_argument(msg);
      }
      st.index = std::stol(digits);
      i = close + 1;
    }
    steps.push_back(st);
    if (i == path.size()) return steps;
    if (path[i] != '.' || i + 1 == path.size())
      throw std::invalid_argument("'" + path + "' is not a scenario path" + form);
    ++i;
  }
}

/// The node at a parameter path inside root, created for map keys that are absent.
YAML::Node node_at(const YAML::Node& root, const std::string& path) {
  YAML::Node cur = root;
  std::string here;
  for (const PathStep& st : parse_path(path)) {
    if (!cur.IsMap() && !cur.IsNull())
      throw std::invalid_argument("'" + here + "' holds a value, not keys");
    here += (here.empty() ? "" : ".") + st.key;
    cur.reset(cur[st.key]);
    if (st.index >= 0) {
      if (!cur.IsSequence() || static_cast<std::size_t>(st.index) >= cur.size()) {
        std::string msg = "no element ";
        msg += std::to_string(st.index);
        msg += " in '" + here + "'";
        if (cur.IsSequence()) msg += " (it has " + std::to_string(cur.size()) + ")";
        throw std::invalid_argument(msg);
      }
      cur.reset(cur[static_cast<std::size_t>(st.index)]);
      here += '[';
      here += std::to_string(st.index);
      here += ']';
    }
  }
  return cur;
}

/// Sets the parameter d to `value` (as sampled) in a scenario tree: a scalar field takes the
/// text, a section is replaced by the mapping the text holds.
void assign(YAML::Node& root, const Distribution& d, const std::string& value) {
  YAML::Node target = node_at(root, d.path);
  if (d.mapping) {
    target = YAML::Load(value);
  } else {
    target = value;
    target.SetTag("?");  // a plain scalar, as the text written out and read again has it
  }
}

/// An integer written plainly (no sign but '-', no exponent, no fraction) in [lo, hi].
template <class Int>
Int integer(const std::string& source, const YAML::Node& n, const std::string& path, Int lo,
            Int hi) {
  if (!n.IsScalar()) fail(source, n, path, "must be an integer");
  if (quoted(n))
    fail(source, n, path, "must be an integer, not a string (write it without quotes)");
  const std::string& t = n.Scalar();
  Int v{};
  const auto res = std::from_chars(t.data(), t.data() + t.size(), v);
  const bool whole = res.ptr == t.data() + t.size() && !t.empty();
  std::string allowed = " (allowed [";  // appended: GCC 12's -Wrestrict misfires on "[" + s
  allowed += std::to_string(lo);
  allowed += ", ";
  allowed += std::to_string(hi);
  allowed += "])";
  // An unsigned type does not read a '-': a negative integer is out of range, not malformed.
  const bool negative = std::is_unsigned_v<Int> && t.size() > 1 && t[0] == '-' &&
                        t.find_first_not_of("0123456789", 1) == std::string::npos;
  if (negative || (whole && res.ec == std::errc::result_out_of_range))
    fail(source, n, path, t + " is out of range" + allowed);
  if (!whole || res.ec != std::errc()) {
    fail(source, n, path, "'" + t + "' is not an integer" + allowed);
  }
  if (v < lo || v > hi) fail(source, n, path, t + " is out of range" + allowed);
  return v;
}

/// Runs `build`, which parses a scenario the campaign made (source `generated`); its error names a
/// line of that made-up text, so it is restated at `at` in the campaign file, after `lead`.
template <class F>
void restated(const std::string& source, const YAML::Node& at, const std::string& path,
              const std::string& lead, const std::string& generated, F&& build) {
  try {
    build();
  } catch (const ScenarioError& e) {
    std::string msg = e.what();
    if (msg.compare(0, generated.size(), generated) == 0) {
      std::size_t k = generated.size();  // past ":LINE:COL: "
      while (k < msg.size() && (msg[k] == ':' || std::isdigit(static_cast<unsigned char>(msg[k]))))
        ++k;
      while (k < msg.size() && msg[k] == ' ') ++k;
      msg = msg.substr(k);
    }
    fail(source, at, path, lead + msg);
  }
}

/// A string value: a scalar, not a list or mapping.
std::string text(const std::string& source, const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) fail(source, n, path, "must be a string");
  return n.Scalar();
}

/// The most values of one choice or grid, and of all of them together: each choice value is
/// checked by building its scenario when the campaign is read (some 2 ms each).
constexpr std::size_t kMaxValues = 1000;
constexpr std::size_t kMaxAllValues = 10000;
/// The most grid cells (and runs) of a campaign.
constexpr std::size_t kMaxRuns = 100000000;

std::vector<std::string> compute_metric_names(const Campaign& c);

/// Deep merge: a mapping merges key by key, anything else replaces the value below it.
void merge_into(YAML::Node base, const YAML::Node& over) {
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    if (kv.second.IsMap() && base[key] && base[key].IsMap()) {
      merge_into(base[key], kv.second);
    } else {
      base[key] = YAML::Clone(kv.second);
    }
  }
}

}  // namespace

std::size_t Campaign::grid_cells() const {
  // The loader refuses more than kMaxRuns cells, so this product cannot overflow.
  std::size_t n = 1;
  for (const Distribution& d : parameters) {
    if (d.kind == Distribution::Kind::kGrid) n *= d.values.size();
  }
  return n;
}

std::string Campaign::canonical() const {
  std::ostringstream os;
  // Not `runs`: run i depends on (campaign, i) alone, so a campaign grown or shrunk is the same
  // campaign (its finished runs stay valid).
  os << "name: " << name << "\nseed: " << seed << "\nparameters:\n";
  static const char* kinds[] = {"uniform", "normal", "choice", "grid"};
  for (const Distribution& d : parameters) {
    os << "  " << d.path << ": " << kinds[static_cast<int>(d.kind)] << " [";
    if (d.kind == Distribution::Kind::kUniform || d.kind == Distribution::Kind::kNormal) {
      os << format_number(d.a) << ", " << format_number(d.b);
    } else {
      for (std::size_t i = 0; i < d.values.size(); ++i) os << (i ? ", " : "") << d.values[i];
    }
    os << "]\n";
  }
  os << "base: |\n";
  std::istringstream base(base_yaml);
  for (std::string line; std::getline(base, line);) os << "  " << line << "\n";
  return os.str();
}

Campaign parse_campaign(const std::string& yaml_text, const std::string& source,
                        const std::string& base_dir) {
  const YAML::Node root = load_strict_yaml(yaml_text, source);
  if (!root.IsMap()) throw ScenarioError(source + ": (top level): a campaign must be a mapping");
  Campaign c;
  c.source = source;
  for (const auto& kv : root) {
    const std::string& k = kv.first.Scalar();
    if (k != "name" && k != "base" && k != "scenario" && k != "overrides" && k != "runs" &&
        k != "seed" && k != "parameters") {
      fail(source, kv.first, k,
           "unknown key (known: name, base, scenario, overrides, runs, seed, parameters)");
    }
  }
  if (root["name"]) {
    c.name = text(source, root["name"], "name");
    // Run i's scenario is named NAME_i: that name must be a valid one for the largest i.
    if (std::string why = name_problem(c.name); !why.empty())
      fail(source, root["name"], "name", why);
    if (c.name.size() + 10 > kMaxNameBytes) {
      fail(source, root["name"], "name",
           "is " + std::to_string(c.name.size()) + " bytes long (allowed at most " +
               std::to_string(kMaxNameBytes - 10) + ": runs are named NAME_<run>)");
    }
  }
  if (root["base"] && root["scenario"])
    fail(source, root["base"], "base", "give either base (a file) or scenario (inline), not both");
  if (root["scenario"] && !root["scenario"].IsMap() && !root["scenario"].IsNull())
    fail(source, root["scenario"], "scenario", "must be a mapping of scenario keys");
  const YAML::Node overrides = root["overrides"];
  if (overrides && !overrides.IsMap())
    fail(source, overrides, "overrides",
         "must be a mapping of scenario keys (merged into the base)");
  Scenario base;
  if (root["base"]) {
    const std::string given = text(source, root["base"], "base");
    if (given.empty()) fail(source, root["base"], "base", "must name a scenario file");
    std::filesystem::path p = given;
    if (p.is_relative()) p = std::filesystem::path(base_dir.empty() ? "." : base_dir) / p;
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) {
      const std::filesystem::path folder =
          std::filesystem::absolute(base_dir.empty() ? "." : base_dir, ec).lexically_normal();
      const std::string shown = folder.string().size() > 1 && folder.string().back() == '/'
                                    ? folder.string().substr(0, folder.string().size() - 1)
                                    : folder.string();
      fail(source, root["base"], "base",
           "'" + given + "' not found" +
               (std::filesystem::path(given).is_relative()
                    ? " (relative to the campaign file's folder " + shown + ")"
                    : ""));
    }
    if (overrides) {
      const std::string base_text = read_input_file(p.string(), "scenario file");
      // The base alone must be valid (its own file:line:col messages).
      (void)parse_scenario(base_text, p.string());
      YAML::Node merged = load_strict_yaml(base_text, p.string());
      if (merged.IsNull()) merged = YAML::Node(YAML::NodeType::Map);
      merge_into(merged, overrides);
      YAML::Emitter em;
      emit_keeping_quotes(em, merged);
      base = parse_scenario(em.c_str(), p.string() + " (with the overrides of " + source + ")");
    } else {
      base = load_scenario(p.string());
    }
  } else {
    YAML::Node inline_scenario = root["scenario"] && root["scenario"].IsMap()
                                     ? YAML::Clone(root["scenario"])
                                     : YAML::Node(YAML::NodeType::Map);
    if (overrides) merge_into(inline_scenario, overrides);
    YAML::Emitter em;
    emit_keeping_quotes(em, inline_scenario);
    base = parse_scenario(em.c_str(),
                          source + (root["scenario"] ? " (scenario)" : " (default scenario)"));
  }
  c.base_yaml = emit_scenario(base);
  c.full_yaml = emit_scenario(base, true);
  if (root["runs"]) c.runs = integer<std::size_t>(source, root["runs"], "runs", 1, kMaxRuns);
  if (root["seed"]) {
    c.seed = integer<std::uint64_t>(source, root["seed"], "seed", 0,
                                    std::numeric_limits<std::uint64_t>::max());
  }
  const YAML::Node params = root["parameters"];
  if (params && !params.IsMap())
    fail(source, params, "parameters", "must be a mapping of scenario paths to distributions");
  if (params) {
    const YAML::Node resolved = YAML::Load(c.full_yaml);
    std::size_t cells = 1, grids = 0, all_values = 0;
    for (const auto& kv : params) {
      Distribution d;
      d.path = kv.first.Scalar();
      const std::string where = "parameters." + d.path;
      bool number_field = d.path == "seed";
      bool section = false;  // the path names a mapping: its values are mappings that replace it
      for (const Distribution& other : c.parameters) {
        if (other.path == d.path) fail(source, kv.first, where, "is given twice");
      }
      if (d.path != "seed") {
        try {
          const YAML::Node target = node_at(YAML::Clone(resolved), d.path);
          number_field = numeric_field(target);
          section = target.IsMap();
          if (!target.IsDefined() || target.IsNull()) {
            fail(source, kv.first, where,
                 "is not a scenario field (see the resolved scenario.yaml for the names)");
          }
          if (target.IsSequence())
            fail(source, kv.first, where, "is a list: give an element, e.g. " + d.path + "[0]");
        } catch (const std::invalid_argument& e) {
          fail(source, kv.first, where, e.what());
        }
      }
      const YAML::Node spec = kv.second;
      if (!spec.IsMap() || spec.size() != 1) {
        fail(source, spec, where,
             "must be one of {uniform: [lo, hi]}, {normal: [mean, sigma]}, {choice: [...]}, {grid: "
             "[...]}");
      }
      const std::string kind = spec.begin()->first.Scalar();
      const YAML::Node args = spec.begin()->second;
      if (!args.IsSequence() || args.size() == 0)
        fail(source, args, where + "." + kind, "must be a non-empty list");
      if (args.size() > kMaxValues) {
        fail(source, args, where + "." + kind,
             "has " + std::to_string(args.size()) + " values (allowed at most " +
                 std::to_string(kMaxValues) + ")");
      }
      all_values += args.size();
      if (all_values > kMaxAllValues) {
        fail(source, args, where + "." + kind,
             "with this one, the parameters list " + std::to_string(all_values) +
                 " values (allowed at most " + std::to_string(kMaxAllValues) + " in all)");
      }
      if (d.path == "seed" && kind != "choice" && kind != "grid") {
        fail(source, spec, where,
             "a seed is an integer: give it as {choice: [...]} or {grid: [...]}, not " + kind);
      }
      if (section && kind != "choice" && kind != "grid") {
        fail(source, spec, where,
             "is a section of keys: give {choice: [...]} or {grid: [...]} of mappings (each "
             "replaces the section), or a field inside it, e.g. " +
                 d.path + ".<key>");
      }
      d.mapping = section;
      if (kind == "uniform" || kind == "normal") {
        if (args.size() != 2) fail(source, args, where + "." + kind, "takes exactly two numbers");
        d.kind = kind == "uniform" ? Distribution::Kind::kUniform : Distribution::Kind::kNormal;
        d.a = number(source, args[0], where);
        d.b = number(source, args[1], where);
        if (d.kind == Distribution::Kind::kUniform && d.b < d.a)
          fail(source, args, where, "uniform needs lo <= hi");
        if (d.kind == Distribution::Kind::kNormal && d.b < 0)
          fail(source, args, where, "normal needs sigma >= 0");
      } else if (kind == "choice" || kind == "grid") {
        d.kind = kind == "choice" ? Distribution::Kind::kChoice : Distribution::Kind::kGrid;
        for (const YAML::Node& v : args) {
          if (section && !v.IsMap())
            fail(source, v, where,
                 "is a section of keys: its values must be mappings (each replaces the section)");
          if (!section && !v.IsScalar()) fail(source, v, where, "values must be scalars");
          const std::string value = section ? flow_text(v) : v.Scalar();
          if (number_field && quoted(v))
            fail(source, v, where, "must be a number, not a string (write it without quotes)");
          if (d.path == "seed") {
            (void)integer<long long>(source, v, where, 0, std::numeric_limits<long long>::max());
          }
          if (d.kind == Distribution::Kind::kChoice && d.path != "seed" &&
              std::find(d.values.begin(), d.values.end(), value) == d.values.end()) {
            // The base with this value alone must be a valid scenario.
            std::string generated = source;
            generated += " (";
            generated += where;
            generated += " = ";
            generated += value;
            generated += ")";
            restated(source, v, where, "", generated, [&] {
              YAML::Node with = YAML::Clone(resolved);
              assign(with, d, value);
              YAML::Emitter em;
              em << with;
              (void)parse_scenario(em.c_str(), generated);
            });
          }
          d.values.push_back(value);
        }
        if (d.kind == Distribution::Kind::kGrid) {
          ++grids;
          if (cells > kMaxRuns / d.values.size()) {
            fail(source, args, where,
                 "with this one, the " + std::to_string(grids) +
                     " grid parameters make more than " + std::to_string(kMaxRuns) +
                     " grid cells (the product of their sizes), more than a campaign can fly");
          }
          cells *= d.values.size();
        }
      } else {
        fail(source, spec, where, "'" + kind + "' is not one of: uniform, normal, choice, grid");
      }
      c.parameters.push_back(d);
    }
  }
  c.metric_columns = compute_metric_names(c);
  // Every grid cell's scenario must be valid (each choice value was tried above); try them.
  for (std::size_t i = 0; i < std::min<std::size_t>(c.grid_cells(), 1000); ++i) {
    const RunSample sample = sample_run(c, i);
    // Appended piece by piece: GCC 12's -Wrestrict misfires on "literal" + std::string.
    std::string lead = "run ";
    lead += std::to_string(i);
    lead += " (";
    for (std::size_t k = 0; k < c.parameters.size(); ++k) {
      if (k) lead += ", ";
      lead += c.parameters[k].path;
      lead += " = ";
      lead += sample.values[k];
    }
    lead += ") is not a valid scenario: ";
    std::string generated = source;
    generated += " run ";
    generated += std::to_string(i);
    restated(source, params.IsDefined() ? params : root, "parameters", lead, generated,
             [&] { (void)scenario_for(c, sample); });
  }
  return c;
}

Campaign load_campaign(const std::string& path) {
  return parse_campaign(read_input_file(path, "campaign file"), path,
                        std::filesystem::path(path).parent_path().string());
}

RunSample sample_run(const Campaign& c, std::size_t i) {
  RunSample s;
  s.index = i;
  sim::Random rng(splitmix64(c.seed * 0x100000001B3ull ^ splitmix64(i)));
  s.seed =
      splitmix64(c.seed ^ (0xA24BAED4963EE407ull * (i + 1))) >> 1;  // fits YAML's signed integer
  std::size_t cell = i % c.grid_cells();
  for (const Distribution& d : c.parameters) {
    std::string v;
    switch (d.kind) {
      case Distribution::Kind::kUniform:
        v = format_number(d.a + (d.b - d.a) * rng.uniform());
        break;
      case Distribution::Kind::kNormal:
        v = format_number(d.a + d.b * rng.normal());
        break;
      case Distribution::Kind::kChoice: {
        const auto k =
            static_cast<std::size_t>(rng.uniform() * static_cast<double>(d.values.size()));
        v = d.values[std::min(k, d.values.size() - 1)];
        break;
      }
      case Distribution::Kind::kGrid:
        v = d.values[cell % d.values.size()];
        cell /= d.values.size();
        break;
    }
    if (d.path == "seed") {
      try {
        s.seed = static_cast<std::uint64_t>(std::stoull(v));
      } catch (const std::exception&) {
        throw ScenarioError(c.source + ": parameters.seed: '" + v +
                            "' is not a non-negative integer");
      }
    }
    s.values.push_back(v);
  }
  return s;
}

namespace {

/// The sample's values written into a copy of the base's tree.
YAML::Node sampled_tree(const Campaign& c, const RunSample& s, const YAML::Node& base) {
  YAML::Node root = YAML::Clone(base);
  for (std::size_t k = 0; k < c.parameters.size(); ++k) {
    if (c.parameters[k].path == "seed") continue;
    assign(root, c.parameters[k], s.values[k]);
  }
  root["seed"] = std::to_string(s.seed);
  root["name"] = c.name + "_" + std::to_string(s.index);
  return root;
}

}  // namespace

Scenario scenario_for(const Campaign& c, const RunSample& s) {
  const std::string& text = c.full_yaml.empty() ? c.base_yaml : c.full_yaml;
  const std::string source = c.source + " run " + std::to_string(s.index);
  // The base's tree is loaded once per campaign and thread, and each run reads its copy directly:
  // loading the text, writing it back out and loading that again took 3 ms a run, a sixth of a
  // 60 s flight. (A thread's campaign is recognised by its text.)
  thread_local std::string cached_text;
  thread_local YAML::Node cached_tree;
  if (cached_text != text) {
    cached_tree.reset(YAML::Load(text));  // reset, not =: assigning would merge, keeping the old
    cached_text = text;
  }
  try {
    return parse_scenario(sampled_tree(c, s, cached_tree), source);
  } catch (const ScenarioError&) {
    // An invalid sample: the same scenario again as text, whose message gives the line.
  }
  return parse_scenario(sample_yaml(c, s), source);
}

std::string sample_yaml(const Campaign& c, const RunSample& s) {
  YAML::Emitter em;
  em << sampled_tree(c, s, YAML::Load(c.full_yaml.empty() ? c.base_yaml : c.full_yaml));
  return em.c_str();
}

namespace {

// Run i's sample in row and its scenario in s; false (the row invalid, with the reason) for a
// sample that makes no valid scenario.
bool campaign_scenario(const Campaign& c, std::size_t i, RunRow& row, Scenario& s) {
  row = RunRow{};
  row.sample = sample_run(c, i);
  try {
    s = scenario_for(c, row.sample);
  } catch (const ScenarioError& e) {
    row.valid = false;
    row.error = e.what();
    return false;
  }
  return true;
}

// The row's metrics from its flight.
void fill_row(RunRow& row, const RunResult& r);

}  // namespace

RunRow run_campaign_run(const Campaign& c, std::size_t i) {
  RunRow row;
  Scenario s;
  if (!campaign_scenario(c, i, row, s)) return row;
  fill_row(row, run_scenario(s, {nullptr, false}));  // metrics only: no log kept
  return row;
}

namespace {

void fill_row(RunRow& row, const RunResult& r) {
  if (!r.summary.crashed() && r.summary.status == FlightStatus::kNotFlown) {
    row.valid = false;  // a refused hover calibration: the sample's mission was not flown
    row.error = r.summary.failure;
    return;
  }
  row.crashed = r.summary.crashed();
  row.max_abs_e = r.summary.max_abs_e;
  row.diverged = row.crashed || row.max_abs_e > 2.0;
  row.phases = r.summary.phases;
  for (PhaseMetrics& p : row.phases) {  // nothing flown in the phase (a crash before it): n/a
    if (p.samples == 0) p.rms_ez = p.rms_e = p.max_abs_ez = -1.0;
  }
  row.convergence_time = r.summary.observer.convergence_time;
  row.rms_error_ratio = r.summary.observer.rms_error_ratio;
  // The worst over the fault windows; empty when there is none, or one of them has no value.
  auto worst = [&](auto member) {
    std::optional<double> w;
    for (const FaultResponseMetrics& m : r.summary.fault_response) {
      if (!(m.*member)) return std::optional<double>();
      w = std::max(w.value_or(0.0), *(m.*member));
    }
    return w;
  };
  row.converged = r.summary.observer.converged;
  row.max_abs_ez_after_onset = worst(&FaultResponseMetrics::max_abs_ez_after_onset);
  row.max_abs_ez_after_removal = worst(&FaultResponseMetrics::max_abs_ez_after_removal);
  row.landed = r.summary.status == FlightStatus::kLanded;
  row.flight_s = r.summary.crash     ? r.summary.crash->time_s
                 : r.summary.landing ? r.summary.landing->time_s
                                     : r.summary.duration;
  if (r.summary.alarm) {
    row.detection_delay = r.summary.alarm->detection_delay_s;
    row.false_alarms = static_cast<double>(r.summary.alarm->false_alarms);
  }
  if (r.summary.failsafe) row.failsafe_time = r.summary.failsafe->triggered_s;
  if (r.summary.landing) row.touchdown_speed = r.summary.landing->speed_mps;
  if (r.summary.crash && r.summary.crash->impact_speed_mps)
    row.touchdown_speed = *r.summary.crash->impact_speed_mps;
}

}  // namespace

namespace {

const std::vector<std::string>& metric_names(const Campaign& c);

std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string out = "\"";
  for (char ch : v) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string opt_number(double v) { return v < 0 ? "" : format_number(v); }

/// The metric columns that are not per phase: max_abs_e, convergence_time,
/// observer_rms_error_ratio, observer_converged, max_abs_ez_after_onset, max_abs_ez_after_removal,
/// flight_time, detection_delay, false_alarms, failsafe_time, touchdown_speed.
constexpr std::size_t kOtherMetrics = 11;

/// Metric columns (after index, seed, parameters, status).
std::vector<std::string> compute_metric_names(const Campaign& c) {
  const Scenario base = parse_scenario(c.base_yaml, c.source);
  std::vector<std::string> names = {"max_abs_e"};
  for (const Phase& p : base.phases) {
    const std::string tag = format_number(p.t0) + "_" + format_number(p.t1);
    for (const char* m : {"rms_ez_", "rms_e_", "max_abs_ez_"})
      names.push_back(std::string(m) + tag);
  }
  names.emplace_back("convergence_time");
  names.emplace_back("observer_rms_error_ratio");
  names.emplace_back("observer_converged");
  names.emplace_back("max_abs_ez_after_onset");
  names.emplace_back("max_abs_ez_after_removal");
  names.emplace_back("flight_time");
  names.emplace_back("detection_delay");
  names.emplace_back("false_alarms");
  names.emplace_back("failsafe_time");
  names.emplace_back("touchdown_speed");
  return names;
}

const std::vector<std::string>& metric_names(const Campaign& c) { return c.metric_columns; }

// -1: no value (an empty cell in runs.csv, a failure in the aggregate).
std::vector<double> metric_values(const RunRow& r, std::size_t n_phases) {
  std::vector<double> v = {r.max_abs_e};
  for (std::size_t p = 0; p < n_phases; ++p) {
    if (p < r.phases.size()) {
      v.push_back(r.phases[p].rms_ez);
      v.push_back(r.phases[p].rms_e);
      v.push_back(r.phases[p].max_abs_ez);
    } else {
      v.insert(v.end(), 3, -1.0);
    }
  }
  v.push_back(r.convergence_time.value_or(-1.0));
  v.push_back(r.rms_error_ratio.value_or(-1.0));
  v.push_back(r.converged ? (*r.converged ? 1.0 : 0.0) : -1.0);
  v.push_back(r.max_abs_ez_after_onset.value_or(-1.0));
  v.push_back(r.max_abs_ez_after_removal.value_or(-1.0));
  v.push_back(r.flight_s);
  v.push_back(r.detection_delay.value_or(-1.0));
  v.push_back(r.false_alarms);
  v.push_back(r.failsafe_time.value_or(-1.0));
  v.push_back(r.touchdown_speed.value_or(-1.0));
  return v;
}

}  // namespace

std::string runs_csv_header(const Campaign& c) {
  std::string h = "run,seed";
  // Appended piece by piece: `"," + string` trips GCC 12's -Wrestrict false positive at -O3.
  for (const Distribution& d : c.parameters) {
    h += ',';
    h += csv_field(d.path);
  }
  h += ",valid,crashed,diverged,landed";
  for (const std::string& m : metric_names(c)) {
    h += ',';
    h += m;
  }
  return h + ",error\n";
}

std::string runs_csv_row(const Campaign& c, const RunRow& r) {
  // Appended piece by piece: `"," + string` trips GCC 12's -Wrestrict false positive at -O3.
  std::string line = std::to_string(r.sample.index);
  line += ',';
  line += std::to_string(r.sample.seed);
  for (const std::string& v : r.sample.values) {
    line += ',';
    line += csv_field(v);
  }
  for (const bool flag : {r.valid, r.crashed, r.diverged, r.landed}) {
    line += ',';
    line += flag ? '1' : '0';
  }
  const std::size_t n_metrics = metric_names(c).size();
  const std::size_t n_phases = (n_metrics - kOtherMetrics) / 3;
  for (double x : metric_values(r, n_phases)) {
    line += ',';
    if (r.valid) line += opt_number(x);
  }
  line += ',';
  line += csv_field(r.error);
  line += '\n';
  return line;
}

bool parse_runs_csv_row(const Campaign& c, const std::string& line, RunRow& out) {
  // Split respecting quotes.
  std::vector<std::string> f;
  std::string cur;
  bool q = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (q) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (ch == '"') {
        q = false;
      } else {
        cur += ch;
      }
    } else if (ch == '"') {
      q = true;
    } else if (ch == ',') {
      f.push_back(cur);
      cur.clear();
    } else if (ch != '\n') {
      cur += ch;
    }
  }
  f.push_back(cur);
  const std::vector<std::string>& metrics = metric_names(c);
  const std::size_t expected = 2 + c.parameters.size() + 4 + metrics.size() + 1;
  if (f.size() != expected) return false;
  try {
    std::size_t k = 0;
    out = RunRow{};
    out.sample.index = std::stoull(f[k++]);
    out.sample.seed = std::stoull(f[k++]);
    for (std::size_t p = 0; p < c.parameters.size(); ++p) out.sample.values.push_back(f[k++]);
    out.valid = f[k++] == "1";
    out.crashed = f[k++] == "1";
    out.diverged = f[k++] == "1";
    out.landed = f[k++] == "1";
    auto num = [&](const std::string& s) { return s.empty() ? -1.0 : std::stod(s); };
    out.max_abs_e = num(f[k++]);
    const std::size_t n_phases = (metrics.size() - kOtherMetrics) / 3;
    for (std::size_t p = 0; p < n_phases; ++p) {
      PhaseMetrics m;
      m.rms_ez = num(f[k++]);
      m.rms_e = num(f[k++]);
      m.max_abs_ez = num(f[k++]);
      out.phases.push_back(m);
    }
    auto opt = [](const std::string& s) {
      return s.empty() ? std::optional<double>() : std::optional<double>(std::stod(s));
    };
    out.convergence_time = opt(f[k++]);
    out.rms_error_ratio = opt(f[k++]);
    const std::string conv = f[k++];
    if (!conv.empty() && conv != "0" && conv != "1") return false;
    if (!conv.empty()) out.converged = conv == "1";
    out.max_abs_ez_after_onset = opt(f[k++]);
    out.max_abs_ez_after_removal = opt(f[k++]);
    out.flight_s = num(f[k++]);
    out.detection_delay = opt(f[k++]);
    out.false_alarms = num(f[k++]);
    out.failsafe_time = opt(f[k++]);
    out.touchdown_speed = opt(f[k++]);
    out.error = f[k++];
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

namespace {
double percentile(std::vector<double> v, double q) {  // nearest-rank on sorted values
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}
}  // namespace

void CampaignCounts::add(const RunRow& r) noexcept {
  crashed += r.crashed ? 1 : 0;
  diverged_only += r.diverged_only() ? 1 : 0;
  invalid += r.valid ? 0 : 1;
  if (!r.valid) return;
  landed += r.landed ? 1 : 0;
  failsafes += r.failsafe_time ? 1 : 0;
  false_alarms += r.false_alarms > 0 ? static_cast<std::size_t>(r.false_alarms) : 0;
  flight_s += std::max(0.0, r.flight_s);
}

CampaignCounts count_outcomes(const std::vector<RunRow>& rows) {
  CampaignCounts k;
  for (const RunRow& r : rows) k.add(r);
  return k;
}

CampaignAggregate::CampaignAggregate(const Campaign& c)
    : c_(&c), values_(metric_names(c).size()), failures_(metric_names(c).size(), 0) {
  const bool grid = std::any_of(c.parameters.begin(), c.parameters.end(),
                                [](const auto& d) { return d.kind == Distribution::Kind::kGrid; });
  if (grid && c.grid_cells() <= kMaxTableCells) cells_.resize(c.grid_cells());
}

void CampaignAggregate::add(const RunRow& r) {
  ++runs_;
  counts_.add(r);
  if (!cells_.empty()) {
    Cell& k = cells_[r.sample.index % cells_.size()];
    ++k.runs;
    if (!r.valid || r.diverged) {
      ++k.failed;
    } else {
      if (r.converged) {
        ++k.abrupt;
        k.converged += *r.converged ? 1 : 0;
      }
      if (r.rms_error_ratio) k.ratio.push_back(*r.rms_error_ratio);
      if (r.max_abs_ez_after_onset) k.onset.push_back(*r.max_abs_ez_after_onset);
      if (r.max_abs_ez_after_removal) k.removal.push_back(*r.max_abs_ez_after_removal);
    }
  }
  const std::vector<std::string>& names = metric_names(*c_);
  const std::size_t n_phases = (names.size() - kOtherMetrics) / 3;
  const std::vector<double> v = metric_values(r, n_phases);
  for (std::size_t m = 0; m < names.size(); ++m) {
    // A gradual fault has no convergence time (not a failure): its error is defined without one.
    if (names[m] == "convergence_time" && r.valid && !r.diverged && !r.convergence_time &&
        r.rms_error_ratio) {
      continue;
    }
    // No abrupt window (a gradual fault, no fault, no observer): convergence is not defined.
    if (names[m] == "observer_converged" && r.valid && !r.diverged && !r.converged) continue;
    const double x = r.valid ? v[m] : -1.0;
    if (!r.valid || r.diverged || x < 0 || !std::isfinite(x)) {
      ++failures_[m];
      continue;
    }
    values_[m].push_back(x);
  }
}

std::vector<std::pair<std::string, CampaignAggregate::Stat>> CampaignAggregate::stats() const {
  const std::vector<std::string>& names = metric_names(*c_);
  std::vector<std::pair<std::string, Stat>> out;
  for (std::size_t m = 0; m < names.size(); ++m) {
    const std::vector<double>& v = values_[m];
    Stat s;
    s.failures = failures_[m];
    s.count = v.size();
    if (!v.empty()) {
      double sum = 0;
      for (double x : v) sum += x;
      s.mean = sum / static_cast<double>(v.size());
      s.p50 = percentile(v, 0.50);
      s.p95 = percentile(v, 0.95);
      s.max = *std::max_element(v.begin(), v.end());
    }
    out.emplace_back(names[m], s);
  }
  return out;
}

std::string CampaignAggregate::csv() const {
  std::string out = "metric,mean,p50,p95,max,count,failures\n";
  for (const auto& [name, s] : stats()) {
    // No value at all: empty cells, not a mean of 0.
    // (has_values, not s: clang 14 cannot capture a structured binding in a lambda)
    const bool has_values = s.count > 0;
    auto v = [&](double x) { return has_values ? format_number(x) : std::string(); };
    out += name + "," + v(s.mean) + "," + v(s.p50) + "," + v(s.p95) + "," + v(s.max) + "," +
           std::to_string(s.count) + "," + std::to_string(s.failures) + "\n";
  }
  return out;
}

std::vector<std::string> CampaignAggregate::cell_stats(const Cell& k, bool markdown) const {
  std::vector<std::string> out;
  char buf[64];
  for (const std::vector<double>* v : {&k.ratio, &k.onset, &k.removal}) {
    for (const double q : {0.5, 1.0}) {
      if (v->empty()) {
        out.emplace_back(markdown ? "n/a" : "");
      } else if (markdown) {
        std::snprintf(buf, sizeof buf, "%.3g", percentile(*v, q));
        out.emplace_back(buf);
      } else {
        out.push_back(format_number(percentile(*v, q)));
      }
    }
  }
  return out;
}

std::string CampaignAggregate::cells_csv() const {
  if (cells_.empty()) return "";
  std::string out;
  for (const Distribution& d : c_->parameters) {
    if (d.kind != Distribution::Kind::kGrid) continue;
    out += csv_field(d.path);
    out += ',';
  }
  out +=
      "runs,failed,abrupt,converged,rms_error_ratio_p50,rms_error_ratio_max,"
      "max_abs_ez_after_onset_p50,max_abs_ez_after_onset_max,max_abs_ez_after_removal_p50,"
      "max_abs_ez_after_removal_max\n";
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const RunSample cell = sample_run(*c_, i);  // the grid values of cell i
    for (std::size_t p = 0; p < c_->parameters.size(); ++p) {
      if (c_->parameters[p].kind != Distribution::Kind::kGrid) continue;
      out += csv_field(cell.values[p]);
      out += ',';
    }
    const Cell& k = cells_[i];
    out += std::to_string(k.runs) + "," + std::to_string(k.failed) + "," +
           std::to_string(k.abrupt) + "," + std::to_string(k.converged);
    for (const std::string& v : cell_stats(k, false)) {
      out += ',';
      out += v;
    }
    out += '\n';
  }
  return out;
}

namespace {
/// "Landed: 3 runs; thrust-margin failsafe: 2 runs; fault alarm: 1 false alarm in 10.0 flight-hours
/// (0.1 per flight-hour)."
std::string safety_line(const CampaignCounts& k) {
  const double hours = k.flight_s / 3600.0;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "Landed: %zu runs; thrust-margin failsafe triggered: %zu runs; fault alarm: %zu "
                "false alarms in %.2f flight-hours (%.3g per flight-hour).\n\n",
                k.landed, k.failsafes, k.false_alarms, hours,
                hours > 0 ? static_cast<double>(k.false_alarms) / hours : 0.0);
  return buf;
}
}  // namespace

std::string CampaignAggregate::markdown() const {
  const CampaignCounts& k = counts_;
  std::string out = "Campaign " + c_->name + ": " + std::to_string(runs_) +
                    " runs: " + std::to_string(k.crashed) + " crashed, " +
                    std::to_string(k.diverged_only) +
                    " diverged without crashing (max |e| > 2 m), " + std::to_string(k.invalid) +
                    " invalid samples\n\n" + safety_line(k) +
                    "Metrics over the valid runs that neither crashed nor diverged; failures: the "
                    "other runs and those\n"
                    "without a value for the metric (e.g. an observer that did not converge; a "
                    "gradual fault has no\n"
                    "convergence time and is left out of that row).\n\n"
                    "| metric | mean | p50 | p95 | max | count | failures |\n"
                    "| --- | --- | --- | --- | --- | --- | --- |\n";
  char buf[256];
  for (const auto& [name, s] : stats()) {
    if (s.count == 0) {
      std::snprintf(buf, sizeof buf, "| %s | n/a | n/a | n/a | n/a | 0 | %zu |\n", name.c_str(),
                    s.failures);
    } else {
      std::snprintf(buf, sizeof buf, "| %s | %.4g | %.4g | %.4g | %.4g | %zu | %zu |\n",
                    name.c_str(), s.mean, s.p50, s.p95, s.max, s.count, s.failures);
    }
    out += buf;
  }
  if (cells_.empty()) return out;
  out +=
      "\nPer grid cell (run i is cell i mod " + std::to_string(cells_.size()) +
      "; its other parameters and its seed vary over the cell's runs).\n"
      "converged: runs whose every abrupt fault window converged (estimate within +-5 % of the "
      "fault), of\n"
      "those with an abrupt window and an observer (n/a: none); rms/size: the estimate's RMS error "
      "over\n"
      "its accuracy interval / the fault's size; max |e_z| [m] in the 5 s after the fault's onset "
      "and\n"
      "after its removal; p50 and worst over the runs that did not fail (crash, divergence, "
      "invalid).\n\n|";
  std::string rule = "|";
  for (const Distribution& d : c_->parameters) {
    if (d.kind != Distribution::Kind::kGrid) continue;
    out += " " + d.path + " |";
    rule += " --- |";
  }
  out +=
      " runs | failed | converged | rms/size p50 | rms/size worst | onset p50 | onset worst | "
      "removal p50 | removal worst |\n";
  out += rule + " --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const RunSample cell = sample_run(*c_, i);
    out += "|";
    for (std::size_t p = 0; p < c_->parameters.size(); ++p) {
      if (c_->parameters[p].kind != Distribution::Kind::kGrid) continue;
      std::string v = cell.values[p];
      for (std::size_t at = v.find('|'); at != std::string::npos; at = v.find('|', at + 2))
        v.replace(at, 1, "\\|");
      out += " " + v + " |";
    }
    const Cell& cl = cells_[i];
    out += " " + std::to_string(cl.runs) + " | " + std::to_string(cl.failed) + " | " +
           (cl.abrupt == 0 ? std::string("n/a")
                           : std::to_string(cl.converged) + "/" + std::to_string(cl.abrupt)) +
           " |";
    for (const std::string& v : cell_stats(cl, true)) out += " " + v + " |";
    out += '\n';
  }
  return out;
}

namespace {
CampaignAggregate aggregate_of(const Campaign& c, const std::vector<RunRow>& rows) {
  CampaignAggregate a(c);
  for (const RunRow& r : rows) a.add(r);
  return a;
}
}  // namespace

std::string aggregate_csv(const Campaign& c, const std::vector<RunRow>& rows) {
  return aggregate_of(c, rows).csv();
}

std::string aggregate_markdown(const Campaign& c, const std::vector<RunRow>& rows) {
  return aggregate_of(c, rows).markdown();
}

}  // namespace supertwist::experiment

namespace supertwist::experiment {

std::size_t RunSelection::next(std::size_t from, std::size_t runs) const noexcept {
  if (from >= runs) return runs;
  // The first i >= from in this shard (i % shard_n == shard_k), then shard by shard.
  std::size_t i = from <= shard_k ? shard_k : from + (shard_k + shard_n - from % shard_n) % shard_n;
  while (i < runs) {
    if ((i / shard_n) % ranks == rank) return i;
    if (runs - i <= shard_n) break;  // the next one would be past the end (and never overflows)
    i += shard_n;
  }
  return runs;
}

std::vector<std::size_t> campaign_indices(const Campaign& c, std::size_t shard_k,
                                          std::size_t shard_n, std::size_t rank,
                                          std::size_t ranks) {
  const RunSelection sel{shard_k, shard_n, rank, ranks};
  std::vector<std::size_t> out;
  for (std::size_t i = sel.next(0, c.runs); i < c.runs; i = sel.next(i + 1, c.runs)) {
    out.push_back(i);
  }
  return out;
}

namespace {
/// campaign.txt as written before the run count was left out of it: the same text with a
/// "runs: N" line after the name; such a directory is the same campaign.
std::string without_runs_line(const std::string& text) {
  const std::size_t at = text.find("\nruns: ");
  if (at == std::string::npos) return text;
  const std::size_t end = text.find('\n', at + 1);
  return end == std::string::npos ? text : text.substr(0, at) + text.substr(end);
}

/// The first line where two campaign texts differ, as "DIR/campaign.txt has 'A', the campaign file
/// 'B'".
std::string first_difference(const std::string& stored, const std::string& now,
                             const std::string& campaign_txt) {
  std::istringstream a(stored), b(now);
  std::string la, lb, section;
  for (;;) {
    const bool ha = static_cast<bool>(std::getline(a, la)),
               hb = static_cast<bool>(std::getline(b, lb));
    if (!ha && !hb) return "";
    if (!ha) la = "(nothing)";
    if (!hb) lb = "(nothing)";
    if (la != lb || !ha || !hb) {
      auto trim = [](std::string s) {
        s.erase(0, s.find_first_not_of(' '));
        return s.size() > 80 ? s.substr(0, 77) + "..." : s;
      };
      return (section.empty() ? "" : "in " + section + ", ") + campaign_txt + " has '" + trim(la) +
             "', the campaign file '" + trim(lb) + "'";
    }
    if (!la.empty() &&
        la[0] != ' ') {  // a top-level line; "parameters:" and "base: |" open a section
      const std::string key = la.substr(0, la.find(':'));
      section = key == "parameters" ? "parameters" : key == "base" ? "the base scenario" : "";
    }
  }
}
}  // namespace

void prepare_campaign_dir(const std::string& dir, const Campaign& c) {
  ensure_directory(dir + "/runs");
  // Once here, not at each of the thousands of run writes (each would list the whole folder).
  remove_dead_temporaries(dir + "/runs");
  const std::string path = dir + "/campaign.txt";
  std::ifstream in(path, std::ios::binary);
  const std::string text = c.canonical();
  if (in) {
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string stored = without_runs_line(ss.str());
    if (stored != text) {
      throw ScenarioError(dir + ": holds results of a different campaign (" +
                          first_difference(stored, text, path) +
                          "; only runs: may differ); use another --out directory");
    }
    if (stored != ss.str()) write_files_atomically(dir, {{"campaign.txt", text}});
    return;
  }
  write_files_atomically(dir, {{"campaign.txt", text}});
}

std::vector<std::size_t> runs_beyond(const std::string& dir, const Campaign& c) {
  std::vector<std::size_t> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/runs", ec)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".csv" || stem.empty() ||
        stem.find_first_not_of("0123456789") != std::string::npos || stem.size() > 18) {
      continue;
    }
    const std::size_t i = std::stoull(stem);
    if (i >= c.runs && std::to_string(i) == stem) out.push_back(i);
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {
// Run i's row from DIR/runs/<i>.csv; false if it is missing or not run i's.
bool read_run_file(const std::string& dir, const Campaign& c, std::size_t i, RunRow& r,
                   std::string& line) {
  std::string path = dir;  // appended piece by piece: GCC 12's -Wrestrict false positive
  path += "/runs/";
  path += std::to_string(i);
  path += ".csv";
  std::ifstream in(path);
  return std::getline(in, line) && parse_runs_csv_row(c, line, r) && r.sample.index == i;
}
}  // namespace

std::vector<RunRow> read_completed_runs(const std::string& dir, const Campaign& c) {
  const std::vector<bool> done = completed_run_set(dir, c);
  std::vector<RunRow> rows;
  std::string line;
  for (std::size_t i = 0; i < done.size(); ++i) {
    RunRow r;
    if (done[i] && read_run_file(dir, c, i, r, line)) rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<bool> completed_run_set(const std::string& dir, const Campaign& c) {
  std::vector<bool> done(c.runs, false);
  std::string line;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir + "/runs", ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string stem = it->path().stem().string();
    if (it->path().extension() != ".csv" || stem.empty() || stem.size() > 19 ||
        stem.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    std::size_t i = 0;
    const auto [end_ptr, err] = std::from_chars(stem.data(), stem.data() + stem.size(), i);
    if (err != std::errc() || end_ptr != stem.data() + stem.size() || i >= c.runs ||
        stem != std::to_string(i)) {
      continue;
    }
    RunRow r;
    if (read_run_file(dir, c, i, r, line)) done[i] = true;
  }
  return done;
}

void write_completed_run(const std::string& dir, const Campaign& c, const RunRow& r) {
  // No scan for dead temporaries here (prepare_campaign_dir() cleaned the folder once), and no
  // fsync: a run file torn by a power cut does not parse when read back, and is flown again.
  write_files_atomically(dir + "/runs",
                         {{std::to_string(r.sample.index) + ".csv", runs_csv_row(c, r)}},
                         WriteMode{false, false});
}

namespace {

// Flies runs on `jobs` threads, each up to `lockstep` at a time in lock-step (LockstepFlights):
// next(slot, index) hands out the next run (false: none left), done(slot, row) takes it back,
// `left` runs have not been handed out yet (at the start); all are called under one lock. Each
// finished run is written to DIR/runs/ (unless dir is empty) before done() sees it. Returns the
// number flown.
std::size_t fly_runs(const std::string& dir, const Campaign& c, unsigned jobs, std::size_t lockstep,
                     std::size_t left, const std::function<bool(std::size_t&, std::size_t&)>& next,
                     const std::function<void(std::size_t, RunRow&&)>& done) {
  if (jobs == 0) jobs = default_jobs();
  std::mutex mu;
  std::size_t flown = 0;
  bool stop = false;
  std::exception_ptr error;
  auto finished = [&](std::size_t slot, RunRow&& row) {
    if (!dir.empty()) write_completed_run(dir, c, row);
    std::lock_guard<std::mutex> lock(mu);
    ++flown;
    done(slot, std::move(row));
  };
  auto worker = [&] {
    try {
      LockstepFlights group(lockstep);
      struct InAir {
        std::size_t tag, slot;
        RunRow row;  // its sample, until its metrics come
      };
      std::vector<InAir> in_air;
      std::size_t tags = 0;
      bool more = true;
      for (;;) {
        // A thread's share of what is left at most: near the end, the last runs spread over every
        // thread instead of filling one group while the others wait.
        std::size_t take = 0;
        {
          std::lock_guard<std::mutex> lock(mu);
          take = std::max<std::size_t>(1, (left + jobs - 1) / jobs);
        }
        while (more && !group.full() && take > 0) {
          std::size_t slot = 0, index = 0;
          {
            std::lock_guard<std::mutex> lock(mu);
            more = !stop && next(slot, index);
            if (more && left > 0) --left;
          }
          if (!more) break;
          RunRow row;
          Scenario s;
          if (!campaign_scenario(c, index, row, s)) {
            finished(slot, std::move(row));
            continue;
          }
          group.add(tags, s, {nullptr, false});  // metrics only: no log kept
          in_air.push_back(InAir{tags++, slot, std::move(row)});
          --take;
        }
        if (group.empty()) return;
        for (auto& [tag, r] : group.fly_until_one_ends()) {
          const auto f = std::find_if(in_air.begin(), in_air.end(),
                                      [tag = tag](const InAir& a) { return a.tag == tag; });
          fill_row(f->row, r);
          finished(f->slot, std::move(f->row));
          in_air.erase(f);
        }
        {
          std::lock_guard<std::mutex> lock(mu);
          if (stop) return;
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
      stop = true;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < jobs; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return flown;
}

// The lock-step group for about `runs` runs on `jobs` threads: no wider than each thread's share,
// so that a few runs still spread over every thread.
std::size_t group_width(std::size_t runs, unsigned jobs, std::size_t lockstep) {
  if (lockstep == 0) throw std::invalid_argument("run_campaign: lockstep must be at least 1");
  return std::clamp<std::size_t>(runs / std::max(1u, jobs == 0 ? default_jobs() : jobs), 1,
                                 lockstep);
}

}  // namespace

std::vector<RunRow> run_campaign(const std::string& dir, const Campaign& c,
                                 const std::vector<std::size_t>& indices, unsigned jobs,
                                 const std::function<void(std::size_t, std::size_t)>& progress,
                                 std::size_t lockstep) {
  std::vector<RunRow> rows(indices.size());
  std::size_t k = 0, finished = 0;
  jobs = std::min<unsigned>(jobs == 0 ? default_jobs() : jobs,
                            static_cast<unsigned>(std::max<std::size_t>(1, indices.size())));
  fly_runs(
      dir, c, jobs, group_width(indices.size(), jobs, lockstep), indices.size(),
      [&](std::size_t& slot, std::size_t& index) {
        if (k >= indices.size()) return false;
        slot = k;
        index = indices[k++];
        return true;
      },
      [&](std::size_t slot, RunRow&& row) {
        rows[slot] = std::move(row);
        if (progress) progress(++finished, indices.size());
      });
  return rows;
}

std::size_t run_campaign(const std::string& dir, const Campaign& c, const RunSelection& sel,
                         const std::vector<bool>& done, unsigned jobs,
                         const std::function<void(const RunRow&)>& on_row, std::size_t lockstep) {
  std::size_t cursor = sel.next(0, c.runs);  // the owned runs in order
  std::size_t left = 0;                      // of them, those to fly (one pass, as the CLI's)
  for (std::size_t i = cursor; i < c.runs; i = sel.next(i + 1, c.runs))
    left += i < done.size() && done[i] ? 0 : 1;
  if (jobs == 0) jobs = default_jobs();
  return fly_runs(
      dir, c, jobs, group_width(left, jobs, lockstep), left,
      [&](std::size_t&, std::size_t& index) {
        while (cursor < c.runs) {
          const std::size_t i = cursor;
          cursor = sel.next(i + 1, c.runs);
          if (!(i < done.size() && done[i])) {
            index = i;
            return true;
          }
        }
        return false;
      },
      [&](std::size_t, RunRow&& row) {
        if (on_row) on_row(row);
      });
}

std::size_t finalize_campaign(const std::string& dir, const Campaign& c, CampaignCounts* counts) {
  const std::vector<bool> done = completed_run_set(dir, c);
  const auto present = static_cast<std::size_t>(std::count(done.begin(), done.end(), true));
  if (present < c.runs) return c.runs - present;
  // runs.csv is streamed, one run file read at a time, in index order.
  StreamedFile csv(dir, "runs.csv");
  csv.append(runs_csv_header(c));
  CampaignAggregate agg(c);
  std::string line;
  for (std::size_t i = 0; i < c.runs; ++i) {
    RunRow r;
    if (!read_run_file(dir, c, i, r, line)) {
      std::string what = dir;
      what += "/runs/";
      what += std::to_string(i);
      what += ".csv: changed while the campaign was being gathered";
      throw OutputError(what);
    }
    csv.append(runs_csv_row(c, r));
    agg.add(r);
  }
  // aggregate.md last: the marker of a complete set.
  std::vector<std::pair<std::string, std::string>> files = {{"aggregate.csv", agg.csv()}};
  if (std::string cells = agg.cells_csv(); !cells.empty()) files.emplace_back("cells.csv", cells);
  files.emplace_back("aggregate.md", agg.markdown());
  write_files_atomically({&csv}, files);
  if (counts != nullptr) *counts = agg.counts();
  return 0;
}

}  // namespace supertwist::experiment
