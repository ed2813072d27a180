// supertwist: thrust-loss fault-tolerant flight control for quadrotors.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "supertwist/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "supertwist " SUPERTWIST_VERSION
      " - thrust-loss fault-tolerant flight control for quadrotors\n"
      "(super-twisting observer + super-twisting position controller)"};
  app.set_version_flag("--version", "supertwist " SUPERTWIST_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  supertwist::cli::register_run(app, exit_code);
  supertwist::cli::register_paper(app, exit_code);
  supertwist::cli::register_compare(app, exit_code);
  supertwist::cli::register_sweep(app, exit_code);
  supertwist::cli::register_fly(app, exit_code);
  supertwist::cli::register_sitl(app, exit_code);
  supertwist::cli::register_plot(app, exit_code);
  supertwist::cli::register_observe_demo(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    // Usage errors are bad input (exit 2); --help and --version exit 0.
    return rc == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "supertwist: error: %s\n", e.what());
    return 2;
  }
  return exit_code;
}
