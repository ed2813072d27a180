// `supertwist identify LOG --out FILE.yaml`: the hover thrust, C_L and C_D of (1b) fitted to a
// recorded flight (learn/identify.hpp), written as a scenario fragment.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "supertwist/commands.hpp"
#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/learn/flight_data.hpp"
#include "supertwist/learn/identify.hpp"
#include "supertwist/ulog/ulog.hpp"

namespace supertwist::cli {
namespace {

namespace ex = supertwist::experiment;
namespace fs = std::filesystem;

struct IdentifyCliOptions {
  std::string log;
  std::string out;
  std::string scenario;
  double mass = std::nan("");
  double motor_lag = 0.025;
  double window = 0.0;
  std::string only = "all";
  bool quiet = false;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// A recorded flight and the scenario that goes with it: a .ulg alone (the scenario only when
/// given), or a log.csv with DIR/scenario.yaml beside it (or the one given), whose thrust.hover,
/// thrust.min/max and model mass and gravity normalise its thrust.
struct LoadedFlight {
  learn::FlightData data;
  std::unique_ptr<ex::Scenario> scenario;  ///< null: none (a .ulg without --scenario)
  std::string warning;
};

LoadedFlight load_flight(const std::string& path, const std::string& scenario_path) {
  LoadedFlight f;
  if (!fs::is_regular_file(path)) throw learn::DataError(path + ": no such file");
  std::string sc = scenario_path;
  const bool csv = ends_with(path, ".csv");
  if (csv && sc.empty()) {
    sc = (fs::path(path).parent_path() / "scenario.yaml").string();
    if (!fs::exists(sc)) {
      throw learn::DataError(path +
                             ": no scenario.yaml beside it (give --scenario, the run's "
                             "scenario, for its thrust.hover and model)");
    }
  }
  if (!sc.empty()) f.scenario = std::make_unique<ex::Scenario>(ex::load_scenario(sc));
  if (csv) {
    const auto& c = f.scenario->config.controller;
    learn::LogCsvThrust th;
    th.hover_thrust = c.normalizer.hover_thrust;
    th.min_thrust = c.normalizer.min_thrust;
    th.max_thrust = c.normalizer.max_thrust;
    th.weight_N = c.model.mass_kg * c.model.gravity;
    f.data = learn::load_log_csv(path, th);
  } else {
    f.data = learn::load_ulog(path, &f.warning);
  }
  return f;
}

}  // namespace

void register_identify(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<IdentifyCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Fit the hover thrust and the lift and drag coefficients of the paper's (1b) to a recorded\n"
      "flight, by least squares on the velocity change over short windows, and write them as a\n"
      "scenario fragment (thrust: {hover}, model: {mass, c_lift, c_drag}; the simulator's\n"
      "matching vehicle: as a comment), with 95 % confidence intervals. LOG is a PX4 ULog (.ulg)\n"
      "or a log.csv of `run` or `fly` (its thrust is normalised with the scenario.yaml beside "
      "it).\n"
      "C_L and C_D need a horizontal manoeuvre: a log without one is refused (exit 2) unless\n"
      "--only hover fits the hover thrust alone.");
  cmd->footer(kExitStatusHelp);
  cmd->add_option("log", o->log, "The flight: a .ulg, or a log.csv")->required();
  cmd->add_option("--out,-o", o->out, "The fragment to write (YAML; replaced atomically)")
      ->required()
      ->type_name("FILE");
  cmd->add_option("--scenario", o->scenario,
                  "Scenario of the flight (default for a log.csv: scenario.yaml beside it): its\n"
                  "thrust.hover/min/max normalise a log.csv's thrust, its model mass and gravity\n"
                  "are the fit's, its model c_lift/c_drag are taken as known by --only hover");
  cmd->add_option("--mass", o->mass,
                  "M [kg] the coefficients are given for (default: the scenario's model.mass, "
                  "else 0.8)")
      ->check(finite_number())
      ->check(unlabelled(CLI::Range(1e-3, 1000.0)));
  cmd->add_option("--motor-lag", o->motor_lag,
                  "Time constant [s] of the motors' first-order lag the thrust command is "
                  "filtered through (0: none)")
      ->check(finite_number())
      ->check(unlabelled(CLI::Range(0.0, 1.0)));
  cmd->add_option("--window", o->window,
                  "Integration window [s] (0: the longer of 0.25 s and 5 velocity sample "
                  "intervals)")
      ->check(finite_number())
      ->check(unlabelled(CLI::Range(0.0, 10.0)));
  cmd->add_option("--only", o->only,
                  "What to fit: all (hover, c_lift, c_drag) or hover (lift and drag taken from\n"
                  "the scenario's model, zero without one)")
      ->check(CLI::IsMember({"all", "hover"}));
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->callback([o, &exit_code]() {
    // A log that cannot be used is bad input: one line, exit 2 (std::invalid_argument in main),
    // and nothing written.
    try {
      const LoadedFlight f = load_flight(o->log, o->scenario);
      learn::IdentifyOptions io;
      io.fit = o->only == "hover" ? learn::IdentifyFit::kHoverOnly : learn::IdentifyFit::kAll;
      io.motor_lag_s = o->motor_lag;
      io.window_s = o->window;
      if (f.scenario) {
        const auto& m = f.scenario->config.controller.model;
        io.mass_kg = m.mass_kg;
        io.gravity = m.gravity;
        io.known_aero = m.aero;
      }
      if (!std::isnan(o->mass)) io.mass_kg = o->mass;
      const learn::IdentifyResult r = learn::identify(f.data, io);
      const fs::path out(o->out);
      const std::string dir = out.has_parent_path() ? out.parent_path().string() : ".";
      ex::ensure_directory(dir);
      ex::write_files_atomically(dir,
                                 {{out.filename().string(), learn::identification_fragment(r)}});
      if (!o->quiet) {
        if (!f.warning.empty()) std::fprintf(stderr, "warning: %s\n", f.warning.c_str());
        std::fputs(learn::identification_summary(r).c_str(), stdout);
        std::printf("  fragment in %s\n", o->out.c_str());
      }
    } catch (const learn::DataError& e) {
      throw std::invalid_argument(e.what());
    } catch (const ulog::ParseError& e) {
      throw std::invalid_argument(e.what());
    }
    exit_code = kExitOk;
  });
}

}  // namespace supertwist::cli
