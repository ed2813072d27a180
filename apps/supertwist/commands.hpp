// Subcommands of the `supertwist` tool. Each registers itself on the CLI11 app and returns
// the process exit code when run: 0 success, 1 a run that failed, 2 bad input.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace supertwist::experiment {
struct Summary;
}

namespace supertwist::cli {

/// Prints a flight's summary (phases, observer, timing) on stdout, as `supertwist run` does.
void print_run_summary(const experiment::Summary& s);

/// `supertwist observe-demo`: the observer alone on a synthetic thrust-loss signal.
void register_observe_demo(CLI::App& app, int& exit_code);
/// `supertwist run SCENARIO --out DIR`: one simulated flight and its result files.
void register_run(CLI::App& app, int& exit_code);
/// `supertwist paper --out DIR`: the paper's four flights and Table I.
void register_paper(CLI::App& app, int& exit_code);
/// `supertwist fly --connect udp://HOST:PORT --scenario FILE --out DIR`: a PX4 vehicle over MAVLink.
void register_fly(CLI::App& app, int& exit_code);
/// `supertwist sitl --listen udp://HOST:PORT --scenario FILE`: the simulator as a MAVLink vehicle.
void register_sitl(CLI::App& app, int& exit_code);
/// `supertwist compare --out DIR [SCENARIOS...]`: every controller on the same flights.
void register_compare(CLI::App& app, int& exit_code);
/// `supertwist sweep CAMPAIGN --out DIR`: Monte Carlo campaigns (threads, shards, MPI).
void register_sweep(CLI::App& app, int& exit_code);
/// `supertwist plot DIR`: PNG figures of a `run` or `paper` directory (Python + matplotlib).
void register_plot(CLI::App& app, int& exit_code);

/// The outcome of drawing figures with `python3 -m supertwist.plot`.
struct PlotOutcome {
  bool ok = false;
  std::string message;  ///< Why it failed (empty on success).
};
/// Runs Debian's python3 (or $SUPERTWIST_PYTHON) on supertwist.plot for DIR, figures into
/// FIGDIR (empty: DIR/figures), with the package found beside this executable (build or install
/// tree). The script's output goes to this process's stdout/stderr.
PlotOutcome draw_figures(const std::string& dir, const std::string& fig_dir, bool quiet);

}  // namespace supertwist::cli
