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
#include "supertwist/learn/flight_data.hpp"
#include "supertwist/learn/identify.hpp"
#include "supertwist/learn_input.hpp"

namespace supertwist::cli {
namespace {

namespace ex = supertwist::experiment;
namespace fs = std::filesystem;

struct IdentifyCliOptions {
  FlightInputOptions input;
  std::string out;
  double mass = std::nan("");
  double motor_lag = 0.025;
  double window = 0.0;
  std::string only = "all";
  bool force = false;
  bool quiet = false;
};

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
  cmd->add_option("log", o->input.log, "The flight: a PX4 ULog, or a log.csv")->required();
  cmd->add_option("--out,-o", o->out, "The fragment to write (YAML)")
      ->required()
      ->type_name("FILE");
  cmd->add_flag("--force", o->force, "Replace --out if it exists");
  cmd->add_option("--scenario", o->input.scenario,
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
    // An unusable log (DataError, ulog::ParseError) or scenario is bad input: exit 2, one line,
    // nothing written.
    const FlightInput in = read_flight(o->input);
    learn::IdentifyOptions io;
    io.fit = o->only == "hover" ? learn::IdentifyFit::kHoverOnly : learn::IdentifyFit::kAll;
    io.motor_lag_s = o->motor_lag;
    io.window_s = o->window;
    io.mass_kg = std::isnan(o->mass) ? in.controller.model.mass_kg : o->mass;
    io.gravity = in.controller.model.gravity;
    io.known_aero = in.controller.model.aero;  // no drag or lift for a ULog without a scenario
    const learn::IdentifyResult r = learn::identify(in.data, io);
    const fs::path out(o->out);
    if (fs::exists(out) && !o->force) {
      throw ex::OutputError(o->out + ": exists (give --force to replace it)");
    }
    const std::string dir = out.has_parent_path() ? out.parent_path().string() : ".";
    ex::ensure_directory(dir);
    ex::write_files_atomically(dir, {{out.filename().string(), learn::identification_fragment(r)}});
    if (!o->quiet) {
      if (!in.warning.empty()) std::fprintf(stderr, "warning: %s\n", in.warning.c_str());
      std::fputs(learn::identification_summary(r).c_str(), stdout);
      std::printf("  wrote %s\n", o->out.c_str());
    }
    exit_code = kExitOk;
  });
}

}  // namespace supertwist::cli
