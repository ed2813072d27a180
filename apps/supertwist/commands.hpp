// Subcommands of the `supertwist` tool. Each registers itself on the CLI11 app and returns
// the process exit code when run: 0 success, 1 a run that failed, 2 bad input.
#pragma once

#include <CLI/CLI.hpp>

namespace supertwist::cli {

/// `supertwist observe-demo`: the observer alone on a synthetic thrust-loss signal.
void register_observe_demo(CLI::App& app, int& exit_code);
/// `supertwist run SCENARIO --out DIR`: one simulated flight and its result files.
void register_run(CLI::App& app, int& exit_code);
/// `supertwist paper --out DIR`: the paper's four flights and Table I.
void register_paper(CLI::App& app, int& exit_code);

}  // namespace supertwist::cli
