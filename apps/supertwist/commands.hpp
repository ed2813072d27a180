// Subcommands of the `supertwist` tool. Each registers itself on the CLI11 app and sets the
// process exit code when run (kExitStatusHelp below, shown by `supertwist --help`).
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <exception>
#include <string>

namespace supertwist::experiment {
struct Summary;
}

namespace supertwist::cli {

/// Prints a flight's summary (phases, observer, timing) on stdout, as `supertwist run` does.
void print_run_summary(const experiment::Summary& s);
/// Exit statuses of `supertwist`.
inline constexpr int kExitOk = 0;  ///< Done; every flight completed.
inline constexpr int kExitFailed =
    1;  ///< A runtime error, or fly: the flight did not go as planned.
inline constexpr int kExitBadInput =
    2;  ///< Bad input: scenario, option, output directory; nothing written.
inline constexpr int kExitCrashed =
    3;  ///< run / paper / sweep --run: a simulated flight crashed (results written).

/// The exit status table, as printed at the end of `supertwist --help` and `supertwist run --help`.
inline constexpr const char* kExitStatusHelp =
    "Exit status:\n"
    "  0  done (run, paper: every flight completed; compare, sweep: also when flights crashed,\n"
    "     which they count and report; fly: flown, or stopped by Ctrl-C and landed)\n"
    "  1  a runtime error (fly: the vehicle was not flown, or a failsafe cut the flight short;\n"
    "     run: the hover calibration was refused, the mission not flown, or the vehicle landed\n"
    "     before the mission's end; observe-demo: the observer did not converge)\n"
    "  2  bad input: a malformed scenario or campaign, a bad option, an output directory that\n"
    "     cannot be written (nothing is written)\n"
    "  3  run, paper, sweep --run: a simulated flight crashed (its results are still written)";

/// `supertwist observe-demo`: the observer alone on a synthetic thrust-loss signal.
void register_observe_demo(CLI::App& app, int& exit_code);
/// `supertwist run SCENARIO --out DIR`: one simulated flight and its result files.
void register_run(CLI::App& app, int& exit_code);
/// `supertwist paper --out DIR`: the paper's four flights and Table I.
void register_paper(CLI::App& app, int& exit_code);
/// `supertwist fly --connect udp://HOST:PORT --scenario FILE --out DIR`: a PX4 vehicle over
/// MAVLink.
void register_fly(CLI::App& app, int& exit_code);
/// `supertwist sitl --listen udp://HOST:PORT --scenario FILE`: the simulator as a MAVLink vehicle.
void register_sitl(CLI::App& app, int& exit_code);
/// `supertwist compare --out DIR [SCENARIOS...]`: every controller on the same flights.
void register_compare(CLI::App& app, int& exit_code);
/// `supertwist sweep CAMPAIGN --out DIR`: Monte Carlo campaigns (threads, shards, MPI).
void register_sweep(CLI::App& app, int& exit_code);
/// `supertwist replay LOG --out DIR`: the observer on a recorded flight (ULog or log.csv).
void register_replay(CLI::App& app, int& exit_code);
/// `supertwist calibrate LOG --out FILE.yaml`: the hover thrust of a recorded flight.
void register_calibrate(CLI::App& app, int& exit_code);
/// `supertwist plot DIR`: PNG figures of a `run` or `paper` directory (Python + matplotlib).
void register_plot(CLI::App& app, int& exit_code);
/// `supertwist identify LOG --out FILE.yaml`: hover thrust, C_L and C_D fitted to a recorded
/// flight.
void register_identify(CLI::App& app, int& exit_code);

/// A validator whose description stays out of the option's type in --help (CLI11 appends it as
/// "FLOAT:FLOAT in [5 - 3600]"); the option's help text states the range instead.
inline CLI::Validator unlabelled(CLI::Validator v) { return v.description(""); }
/// Refuses NaN and infinities (CLI::Range lets NaN through: every comparison with it is false).
inline CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& v) {
        try {
          if (std::isfinite(std::stod(v))) return std::string();
        } catch (const std::exception&) {
        }
        return "'" + v + "' is not a finite number";
      },
      "");
}

/// The outcome of drawing figures with `python3 -m supertwist.plot`.
struct PlotOutcome {
  bool ok = false;
  std::string message;  ///< Why it failed (empty on success).
};
/// Runs Debian's python3 (or $SUPERTWIST_PYTHON) on supertwist.plot for DIR, figures into
/// FIGDIR (empty: DIR/figures), with the package found beside this executable (build or install
/// tree). The script's output goes to this process's stdout/stderr; `header` (if any) is printed by
/// the script above the list of figures it wrote, only when it wrote some.
PlotOutcome draw_figures(const std::string& dir, const std::string& fig_dir, bool quiet,
                         const std::string& header = "");

}  // namespace supertwist::cli
