// supertwist: thrust-loss fault-tolerant flight control for quadrotors.
#include <cstdio>
#include <exception>
#include <string>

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
  supertwist::cli::register_fly(app, exit_code);
  supertwist::cli::register_sitl(app, exit_code);
  supertwist::cli::register_compare(app, exit_code);
  supertwist::cli::register_sweep(app, exit_code);
  supertwist::cli::register_plot(app, exit_code);
  supertwist::cli::register_observe_demo(app, exit_code);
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
      for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) what += " " + sub->get_name();
      what += ")";
    }
    for (char& c : what) c = c == '\n' ? ' ' : c;
    std::fprintf(stderr, "%s: error: %s (see --help)\n", where.c_str(), what.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::string what = e.what();
    for (char& c : what) c = c == '\n' ? ' ' : c;
    std::fprintf(stderr, "supertwist: error: %s\n", what.c_str());
    return 2;
  }
  return exit_code;
}
