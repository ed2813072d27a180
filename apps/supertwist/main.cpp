// supertwist: thrust-loss fault-tolerant flight control for quadrotors.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "supertwist/bridge/offboard_runtime.hpp"
#include "supertwist/commands.hpp"
#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/learn/flight_data.hpp"
#include "supertwist/ulog/ulog.hpp"

namespace {

/// "0.005" from CLI11's "FLOAT in [0.005 - 5]" parts.
std::string range_text(const std::string& d) {
  const std::size_t open = d.find(" in [");
  const std::size_t dash = d.find(" - ", open);
  const std::size_t close = d.rfind(']');
  if (open == std::string::npos || dash == std::string::npos || close == std::string::npos ||
      close < dash)
    return {};
  return d.substr(open + 5, dash - open - 5) + " to " + d.substr(dash + 3, close - dash - 3);
}

bool has_unit(const std::string& text, const std::string& unit) {
  return text.find("[" + unit + "]") != std::string::npos ||
         text.find("[" + unit + ",") != std::string::npos;
}

/// --help that a person reads: every option with a readable type name (SECONDS, FILE, DIR, N, ...),
/// its allowed range in words at the end of its text (not CLI11's "FLOAT:FLOAT in [0.1 - 5]"), and
/// its default shown ("=0.1") unless it is required or means "not set".
void readable_help(CLI::App* app) {
  for (CLI::Option* opt : app->get_options()) {
    if (opt->get_items_expected_max() == 0) continue;  // a flag (or --help)
    const std::string name = opt->get_name();
    std::string desc = opt->get_description();
    std::vector<std::string> allowed;
    for (int i = 0;; ++i) {
      CLI::Validator* v = nullptr;
      try {
        v = opt->get_validator(i);
      } catch (const CLI::OptionNotFound&) {
        break;
      }
      const std::string d = v->get_description();
      if (const std::string r = range_text(d); !r.empty())
        allowed.push_back(r);
      else if (d.size() > 2 && d.find('{') != std::string::npos) {
        std::string set = d.substr(d.find('{') + 1);
        set.erase(set.find('}'));
        for (char& c : set) c = c == ',' ? '/' : c;
        allowed.push_back("one of " + set);
      }
      v->description("");
    }
    if (!allowed.empty()) {
      std::string a;
      for (const std::string& x : allowed) a += (a.empty() ? "" : ", ") + x;
      const bool said = desc.find(a) != std::string::npos;
      if (!said) opt->description(desc + (desc.empty() ? "" : "; ") + a);
    }
    const std::string base = opt->get_type_name().substr(0, opt->get_type_name().find(':'));
    std::string type;
    if ((name == "--out" || name == "dir") && opt->get_type_name() != "FILE")
      type = "DIR";
    else if (name == "scenario" || name == "--scenario" || name == "scenarios" ||
             name == "campaign" || name == "--events" || name == "log" || name == "--out")
      type = "FILE";
    else if (name == "--connect" || name == "--listen")
      type = "URL";
    else if (name == "--jobs")
      type = "N";
    else if (name == "--shard")
      type = "K/N";
    else if (name == "--controllers")
      type = "NAMES";
    else if (name == "--geofence")
      type = "BOX";
    else if (base == "FLOAT" && has_unit(desc, "s"))
      type = "SECONDS";
    else if (base == "FLOAT" && (has_unit(desc, "m/s") || has_unit(desc, "m/s, ENU")))
      type = "M/S";
    else if (base == "FLOAT" && has_unit(desc, "m"))
      type = "METRES";
    else if (base == "FLOAT")
      type = "NUMBER";
    else if (base == "INT" || base == "UINT")
      type = "N";
    else if (base == "TEXT" && !opt->get_expected_max())
      type = "TEXT";
    if (!type.empty()) opt->type_name(type);
    if (!opt->get_required() && opt->get_default_str().empty() &&
        opt->get_items_expected_max() == 1) {
      opt->capture_default_str();
      const std::string d = opt->get_default_str();
      if (d == "nan" || d == "-nan" || d == "inf" || d.empty()) opt->default_str("");
    }
  }
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) readable_help(sub);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"supertwist " SUPERTWIST_VERSION
               " - thrust-loss fault-tolerant flight control for quadrotors\n"
               "(super-twisting observer + super-twisting position controller)"};
  app.footer(supertwist::cli::kExitStatusHelp);
  app.set_version_flag("--version", "supertwist " SUPERTWIST_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  supertwist::cli::register_run(app, exit_code);
  supertwist::cli::register_paper(app, exit_code);
  supertwist::cli::register_fly(app, exit_code);
  supertwist::cli::register_sitl(app, exit_code);
  supertwist::cli::register_compare(app, exit_code);
  supertwist::cli::register_sweep(app, exit_code);
  supertwist::cli::register_replay(app, exit_code);
  supertwist::cli::register_calibrate(app, exit_code);
  supertwist::cli::register_identify(app, exit_code);
  supertwist::cli::register_plot(app, exit_code);
  supertwist::cli::register_observe_demo(app, exit_code);
  readable_help(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; usage errors are bad input: one line naming the subcommand
    // and the problem, exit 2.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::string where = "supertwist";
    for (const CLI::App* sub : app.get_subcommands()) where += " " + sub->get_name();
    std::string what = e.what();
    if (app.get_subcommands().empty() && argc > 1 && argv[1][0] != '-') {
      what = std::string("'") + argv[1] + "' is not a subcommand (one of:";
      for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
        what += " " + sub->get_name();
      what += ")";
    }
    for (char& c : what) c = c == '\n' ? ' ' : c;
    std::fprintf(stderr, "%s: error: %s (see --help)\n", where.c_str(), what.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::string what = e.what();
    for (char& c : what) c = c == '\n' ? ' ' : c;
    std::fprintf(stderr, "supertwist: error: %s\n", what.c_str());
    // Bad input (a scenario, a parameter, an output directory that cannot be written): 2; any
    // other failure while running: 1.
    const bool bad_input =
        dynamic_cast<const supertwist::experiment::ScenarioError*>(&e) != nullptr ||
        dynamic_cast<const supertwist::experiment::OutputError*>(&e) != nullptr ||
        dynamic_cast<const supertwist::bridge::RecorderError*>(&e) != nullptr ||
        dynamic_cast<const supertwist::learn::DataError*>(&e) != nullptr ||
        dynamic_cast<const supertwist::ulog::ParseError*>(&e) != nullptr ||
        dynamic_cast<const std::invalid_argument*>(&e) != nullptr;
    return bad_input ? supertwist::cli::kExitBadInput : supertwist::cli::kExitFailed;
  }
  return exit_code;
}
