// `supertwist replay LOG --out DIR` and `supertwist calibrate LOG --out FILE.yaml`: the observer on
// a recorded flight (a PX4 ULog, or a log.csv of `run` or `fly`), and the hover thrust it implies
// (lib/supertwist/learn/replay.hpp). The flight is read by read_flight() (learn_input.hpp), which
// `identify` shares.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "supertwist/commands.hpp"
#include "supertwist/experiment/output_lock.hpp"
#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/learn/replay.hpp"
#include "supertwist/learn_input.hpp"

namespace supertwist::cli {
namespace ex = supertwist::experiment;

namespace {

struct ReplayCommandOptions {
  FlightInputOptions input;
  std::string out;
  std::string observer;  // "" = the scenario's
  double hover = std::nan("");
  double rate_hz = std::nan("");
  bool no_figures = false;
  bool force = false;
  bool quiet = false;
};

void add_common_options(CLI::App* cmd, ReplayCommandOptions& o) {
  cmd->add_option("log", o.input.log,
                  "The flight: a PX4 ULog (.ulg) or a log.csv of `supertwist run` or `fly`")
      ->required();
  cmd->add_option(
      "--scenario", o.input.scenario,
      "Take the observer, the controller's model (mass, C_L, C_D), the controller rate\n"
      "and the thrust section from this scenario (a log.csv's own scenario.yaml is\n"
      "read by default; a ULog's vehicle is otherwise unknown: no drag, no lift)");
  cmd->add_option("--observer", o.observer, "Observer design (default: the scenario's, paper)")
      ->check(CLI::IsMember({"paper", "adaptive"}));
  cmd->add_option("--hover", o.hover,
                  "Hover thrust the normaliser starts from (default: the log's MPC_THR_HOVER,\n"
                  "or the run's thrust.hover)")
      ->check(unlabelled(CLI::Range(0.001, 0.999)));
  cmd->add_option("--rate", o.rate_hz,
                  "Observer rate [Hz] (default: the scenario's controller rate)")
      ->check(unlabelled(CLI::Range(10.0, 10000.0)));
  cmd->add_flag("--quiet,-q", o.quiet, "Print nothing but errors");
}

learn::ReplayResult replay_flight(const ReplayCommandOptions& o) {
  FlightInput in = read_flight(o.input);  // DataError / ParseError / ScenarioError -> exit 2
  learn::ReplayOptions r;
  r.model = in.controller.model;
  r.observer = in.controller.observer;
  r.rate_hz = in.rate_hz;
  if (o.observer == "adaptive") r.observer.design = control::ObserverDesign::kAdaptive;
  if (o.observer == "paper") r.observer.design = control::ObserverDesign::kPaper;
  if (!std::isnan(o.hover)) r.hover_thrust = o.hover;
  if (!std::isnan(o.rate_hz)) r.rate_hz = o.rate_hz;
  if (!in.warning.empty() && !o.quiet) {
    std::fprintf(stderr, "supertwist: warning: %s\n", in.warning.c_str());
  }
  return learn::replay(in.data, r);
}

void print_estimate(const learn::ReplayResult& r) {
  std::printf(
      "replayed %s (%s, %s observer, %g Hz): %zu steps in %zu airborne interval(s)\n",
      r.data.source.c_str(), r.data.format.c_str(),
      r.options.observer.design == control::ObserverDesign::kAdaptive ? "adaptive" : "paper",
      r.options.rate_hz, r.rows.size(), r.data.airborne.size());
  std::printf("  near-hover window: %.2f s in %zu interval(s)\n", r.window_s, r.window.size());
  std::printf("  hover thrust: %.4f (90 %% within [%.4f, %.4f]; started from %.4f)\n",
              r.estimate.median, r.estimate.q05, r.estimate.q95, r.hover_thrust_used);
  if (r.px4.n > 0) {
    std::printf(
        "  PX4's hover thrust estimator over the window: %.4f (difference %+.4f; valid at %zu of"
        " its %zu steps)\n",
        r.px4.median, r.estimate.median - r.px4.median, r.px4.n, r.estimate.n);
  } else {
    std::printf("  PX4's hover thrust estimator: not in this log\n");
  }
}

}  // namespace

void register_replay(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ReplayCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Run the thrust-loss observer on a recorded flight and estimate the hover thrust:\n"
      "  DIR/log.csv       one row per observer step while airborne (docs/design.md columns)\n"
      "  DIR/summary.json  hover_thrust {estimate, px4}, the near-hover window, the sources\n"
      "  DIR/figures/replay.png  the estimated loss and hover thrust over time "
      "(python3-matplotlib)\n"
      "The log is resampled to the observer rate using at each step only the samples already\n"
      "published. A log without a multicopter flight or a topic the observer needs is refused\n"
      "(exit 2, nothing written).");
  cmd->footer(kExitStatusHelp);
  add_common_options(cmd, *o);
  cmd->add_option(
         "--out,-o", o->out,
         "Output directory (created if needed; only log.csv and summary.json are replaced)")
      ->required();
  cmd->add_flag("--no-figures", o->no_figures, "Do not draw DIR/figures/replay.png");
  cmd->callback([o, &exit_code]() {
    const learn::ReplayResult r = replay_flight(*o);  // everything checked before writing
    const ex::OutputLock lock = ex::OutputLock::exclusive(o->out);
    ex::write_files_atomically(o->out, {{"log.csv", learn::replay_log_csv(r)},
                                        {"summary.json", learn::replay_summary_json(r)}});
    if (!o->quiet) {
      print_estimate(r);
      std::printf("  results in %s/\n", o->out.c_str());
    }
    exit_code = kExitOk;
    if (!o->no_figures) {
      const PlotOutcome figures = draw_figures(o->out, "", o->quiet);
      if (!figures.ok) {
        std::fprintf(stderr, "supertwist replay: figures not drawn: %s\n", figures.message.c_str());
      }
    }
  });
}

void register_calibrate(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ReplayCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Estimate the hover thrust of a recorded flight (as `replay` does) and write it as a\n"
      "scenario fragment, thrust: {hover: ...}, with its spread and PX4's own estimate in\n"
      "comments. Merge it into a scenario to fly `run` or `fly` with the vehicle's real hover\n"
      "thrust.");
  cmd->footer(kExitStatusHelp);
  add_common_options(cmd, *o);
  cmd->add_option("--out,-o", o->out, "The fragment to write (YAML)")
      ->required()
      ->type_name("FILE");
  cmd->add_flag("--force", o->force, "Replace --out if it exists");
  cmd->callback([o, &exit_code]() {
    const learn::ReplayResult r = replay_flight(*o);
    const std::filesystem::path out(o->out);
    if (std::filesystem::exists(out) && !o->force) {
      throw ex::OutputError(o->out + ": exists (give --force to replace it)");
    }
    const std::string dir = out.has_parent_path() ? out.parent_path().string() : ".";
    ex::ensure_directory(dir);
    ex::write_files_atomically(dir, {{out.filename().string(), learn::calibration_fragment(r)}});
    if (!o->quiet) {
      print_estimate(r);
      std::printf("  wrote %s\n", o->out.c_str());
    }
    exit_code = kExitOk;
  });
}

}  // namespace supertwist::cli
