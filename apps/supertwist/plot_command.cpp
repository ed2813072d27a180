// `supertwist plot DIR`: draws the figures of a `run` or `paper` results directory by running
// Debian's Python on the plotting module of the supertwist Python package:
//   /usr/bin/python3 -m supertwist.plot DIR [--out FIGDIR]
// The figures are pure Python (matplotlib), so a reader can redraw or restyle them from a notebook
// (`import supertwist.plot`); this command only finds the interpreter and the package.
//
// The package directory is looked up beside the executable: the build tree (<build>/apps/supertwist
// -> <build>/python) or the install tree (<prefix>/bin -> <prefix>/SUPERTWIST_PYTHON_INSTALL_DIR),
// then the source tree (the plotting code needs no compiled part). $SUPERTWIST_PYTHON overrides the
// interpreter (default /usr/bin/python3, never the first python3 in PATH, which may lack
// matplotlib).
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "supertwist/commands.hpp"
#include "supertwist/experiment/output_lock.hpp"

#ifndef SUPERTWIST_PYTHON_INSTALL_DIR
#define SUPERTWIST_PYTHON_INSTALL_DIR "lib/python3/dist-packages"
#endif
#ifndef SUPERTWIST_PYTHON_SOURCE_DIR
#define SUPERTWIST_PYTHON_SOURCE_DIR ""
#endif

extern char** environ;

namespace supertwist::cli {

namespace fs = std::filesystem;

namespace {

// draw_figures()'s message when supertwist.plot refused the directory and printed the reason
// (one line on stderr): `plot` then adds nothing, so the error stays one line.
constexpr const char* kPlotRejectedInput = "supertwist.plot rejected the directory (reason above)";
constexpr int kPlotExitBadInput = 2;  // supertwist.plot's status for a bad directory (it said why)
constexpr int kPlotExitNoMatplotlib =
    3;  // supertwist.plot's status when matplotlib cannot be imported
constexpr int kExitExecFailed = 127;

std::string interpreter() {
  const char* env = std::getenv("SUPERTWIST_PYTHON");
  return (env && *env) ? env : "/usr/bin/python3";
}

/// The directory holding supertwist/plot.py, or empty.
std::string find_package_parent() {
  std::vector<fs::path> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path bin = exe.parent_path();
    candidates.push_back(bin.parent_path() / "python");                       // build tree
    candidates.push_back(bin.parent_path() / SUPERTWIST_PYTHON_INSTALL_DIR);  // install tree
  }
  if (*SUPERTWIST_PYTHON_SOURCE_DIR)
    candidates.emplace_back(SUPERTWIST_PYTHON_SOURCE_DIR);  // source tree
  for (const fs::path& c : candidates) {
    if (fs::exists(c / "supertwist" / "plot.py", ec)) return fs::weakly_canonical(c, ec).string();
  }
  return {};
}

#if defined(__SANITIZE_ADDRESS__)
// Built with ASan (`make sanitize`): Python loads our instrumented module, so the child needs the
// ASan runtime preloaded (with libstdc++, or ASan cannot intercept __cxa_throw), the very ones this
// process runs with; CPython's allocations at exit are not leaks of ours.
void add_sanitizer_environment(std::vector<std::string>& env) {
  std::ifstream maps("/proc/self/maps");
  std::string asan, cxx;
  for (std::string line; std::getline(maps, line);) {
    const std::size_t slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    if (asan.empty() && path.find("/libasan.so") != std::string::npos) asan = path;
    if (cxx.empty() && path.find("/libstdc++.so") != std::string::npos) cxx = path;
  }
  if (asan.empty()) return;
  std::erase_if(env, [](const std::string& e) {
    return e.starts_with("LD_PRELOAD=") || e.starts_with("ASAN_OPTIONS=");
  });
  env.push_back("LD_PRELOAD=" + asan + (cxx.empty() ? "" : ":" + cxx));
  env.emplace_back("ASAN_OPTIONS=detect_leaks=0:abort_on_error=1");
}
#endif

}  // namespace

PlotOutcome draw_figures(const std::string& dir, const std::string& fig_dir, bool quiet,
                         const std::string& header) {
  const std::string python = interpreter();
  if (access(python.c_str(), X_OK) != 0) {
    return {false, "Python 3 was not found at " + python +
                       " (Debian: apt-get install python3 python3-matplotlib python3-numpy)"};
  }
  const std::string package = find_package_parent();
  if (package.empty()) {
    return {
        false,
        "the supertwist Python package (supertwist/plot.py) was not found beside this executable"};
  }
  std::vector<std::string> args = {python, "-m", "supertwist.plot", dir};
  if (!fig_dir.empty()) args.insert(args.end(), {"--out", fig_dir});
  if (quiet) args.emplace_back("--quiet");
  if (!header.empty()) args.insert(args.end(), {"--header", header});

  // Environment: ours, with PYTHONPATH led by the package and a display-free matplotlib backend.
  const char* old_path = std::getenv("PYTHONPATH");
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "PYTHONPATH=", 11) != 0 && std::strncmp(*e, "MPLBACKEND=", 11) != 0)
      env_strings.emplace_back(*e);
  }
  env_strings.push_back("PYTHONPATH=" + package +
                        ((old_path && *old_path) ? ":" + std::string(old_path) : ""));
  env_strings.emplace_back("MPLBACKEND=Agg");
#if defined(__SANITIZE_ADDRESS__)
  add_sanitizer_environment(env_strings);
#endif
  std::vector<char*> argv, envp;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);

  std::fflush(nullptr);  // no buffered output duplicated into the child
  const pid_t pid = fork();
  if (pid < 0) return {false, std::string("cannot start Python: ") + std::strerror(errno)};
  if (pid == 0) {
    execve(argv[0], argv.data(), envp.data());
    std::fprintf(stderr, "supertwist: cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(kExitExecFailed);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      return {false, std::string("waiting for Python failed: ") + std::strerror(errno)};
  }
  if (WIFEXITED(status)) {
    const int rc = WEXITSTATUS(status);
    if (rc == 0) return {true, {}};
    if (rc == kPlotExitNoMatplotlib) {
      return {false, "matplotlib is not available for " + python +
                         " (Debian: apt-get install python3-matplotlib)"};
    }
    if (rc == kExitExecFailed) return {false, "Python could not be started (" + python + ")"};
    if (rc == kPlotExitBadInput) return {false, kPlotRejectedInput};
    return {false, "supertwist.plot failed (exit status " + std::to_string(rc) + ")"};
  }
  return {false, "supertwist.plot was killed by signal " + std::to_string(WTERMSIG(status))};
}

namespace {

struct PlotOptions {
  std::string dir;
  std::string out;
  bool quiet = false;
};

}  // namespace

void register_plot(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Draw PNG figures (150 dpi) of a results directory from `run`, `paper`, `compare` or\n"
      "`sweep`, into DIR/figures/:\n"
      "  NAME_fig2.png  the paper's Fig. 2 layout: e_x, e_y, e_z; f_loss estimate over the true\n"
      "                 loss; for effectiveness faults the estimated over the true delta-k;\n"
      "                 events marked\n"
      "  NAME_path.png  the flown path over the desired one: top view and altitude\n"
      "  paper_ez.png   (paper directories) the four flights' e_z, like Fig. 2 (a)-(d)\n"
      "  compare_<scenario>.png   (compare directories) e_z and |e| of every controller\n"
      "  campaign_metrics.png     (sweep directories) distributions over the runs of RMS e_z\n"
      "                 per phase, max |e|, observer convergence time and error; failed runs\n"
      "                 counted and marked\n"
      "  campaign_parameters.png  (sweep, 1-4 sampled numeric parameters) max |e| and RMS e_z\n"
      "                 against each parameter, failed runs marked\n"
      "Runs /usr/bin/python3 -m supertwist.plot (needs python3-matplotlib; $SUPERTWIST_PYTHON\n"
      "overrides the interpreter). The same results always give the same PNG bytes.");
  cmd->add_option("dir", o->dir,
                  "Results directory (from `supertwist run`, `paper`, `compare` or `sweep`)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out,-o", o->out, "Where to write the figures (default: DIR/figures)");
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->callback([o, &exit_code]() {
    // Not while a command writes DIR (its files may be half there); other plots may read it.
    const experiment::OutputLock lock = experiment::OutputLock::reader(o->dir);
    const PlotOutcome r = draw_figures(o->dir, o->out, o->quiet);
    if (!r.ok) {
      if (r.message != kPlotRejectedInput) {
        std::fprintf(stderr, "supertwist: error: cannot draw figures: %s\n", r.message.c_str());
      }
      exit_code = kExitBadInput;
      return;
    }
    exit_code = 0;
  });
}

}  // namespace supertwist::cli
