// `supertwist run` and `supertwist paper`: the experiment runner (issue 4).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "supertwist/commands.hpp"
#include "supertwist/experiment/reproduction.hpp"
#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/table1.hpp"

namespace supertwist::cli {

namespace ex = supertwist::experiment;

namespace {

struct RunOptions {
  std::string scenario;
  std::string out;
  bool quiet = false;
  bool no_timing = false;
};

void print_run_summary(const ex::Summary& s) {
  std::printf("%s: %zu rows, %s\n", s.scenario.c_str(), s.rows,
              s.crashed ? ("CRASHED at " + std::to_string(s.crash_time) + " s: " + s.crash_reason).c_str()
                        : "flight completed");
  std::printf("  %-12s %10s %10s %12s\n", "phase [s]", "rms_ez [m]", "rms_e [m]", "max|ez| [m]");
  for (const ex::PhaseMetrics& p : s.phases) {
    std::printf("  %5.1f-%-6.1f %10.4f %10.4f %12.4f\n", p.t0, p.t1, p.rms_ez, p.rms_e, p.max_abs_ez);
  }
  if (!s.observer.windows.empty()) {
    if (s.observer.converged) {
      std::printf("  observer: converged %.3f s after onset, RMS error %.4f N (%.1f %% of the fault)\n",
                  s.observer.convergence_time, s.observer.rms_error_N, 100.0 * s.observer.rms_error_ratio);
    } else {
      std::printf("  observer: did not converge (0.25 s mean error never stayed within 5 %%)\n");
    }
  }
  std::printf("  %.3f s wall time, %.0fx real time\n", s.wall_time_s, s.real_time_factor);
}

}  // namespace

void register_run(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Fly one scenario in the simulator and write its results:\n"
                                            "  DIR/log.csv       one row per controller step (DESIGN.md columns)\n"
                                            "  DIR/summary.json  per-phase RMS errors, observer convergence, timing\n"
                                            "  DIR/scenario.yaml the fully resolved scenario (re-runnable, byte for byte)");
  cmd->add_option("scenario", o->scenario, "Scenario file (YAML); see README 'Writing a scenario'")->required();
  cmd->add_option("--out,-o", o->out, "Output directory (created if needed; only the three files are replaced)")
      ->required();
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->add_flag("--no-timing", o->no_timing,
                "Leave wall time and real-time factor out of summary.json, so every output byte\n"
                "depends on the scenario alone");
  cmd->callback([o, &exit_code]() {
    const ex::Scenario s = ex::load_scenario(o->scenario);  // ScenarioError -> exit 2, nothing written
    ex::ensure_directory(o->out);
    if (!o->quiet) std::fprintf(stderr, "flying %s (%.0f s)...\n", s.name.c_str(), s.config.duration_s);
    const ex::RunResult r = ex::run_scenario(s);
    ex::write_run_results(o->out, s, r.log, r.summary, !o->no_timing);
    if (!o->quiet) {
      print_run_summary(r.summary);
      std::printf("  results in %s/\n", o->out.c_str());
    }
    exit_code = 0;
  });
}

struct PaperOptions {
  std::string out = "out/paper";
  unsigned jobs = 0;
  bool quiet = false;
  bool no_timing = false;
};

void register_paper(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PaperOptions>();
  CLI::App* cmd = app.add_subcommand(
      "paper",
      "Reproduce the paper's four flights (abrupt/gradual x additive/effectiveness thrust loss) and\n"
      "its Table I in simulation, with the shipped scenarios (scenarios/paper/, embedded). Writes\n"
      "DIR/table1.md, DIR/table1.csv and DIR/<scenario>/{log.csv,summary.json,scenario.yaml}; also\n"
      "flies each scenario with sensor noise off for the observer-accuracy check.");
  cmd->add_option("--out,-o", o->out, "Output directory")->capture_default_str();
  cmd->add_option("--jobs,-j", o->jobs, "Parallel flights (0: all cores)")->check(CLI::Range(0u, 1024u));
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->add_flag("--no-timing", o->no_timing, "Leave wall-clock figures out of the summaries");
  cmd->callback([o, &exit_code]() {
    const std::vector<ex::Table1Row>& rows = ex::paper_table1();
    std::vector<ex::Scenario> flights;
    for (const ex::Table1Row& row : rows) {
      flights.push_back(ex::parse_scenario(ex::embedded_scenario_text(row.scenario), "scenarios/paper/" + row.scenario + ".yaml"));
    }
    const std::size_t n = flights.size();
    for (std::size_t i = 0; i < n; ++i) flights.push_back(ex::noiseless_variant(flights[i]));
    ex::ensure_directory(o->out);
    if (!o->quiet) std::fprintf(stderr, "flying %zu paper scenarios (+ %zu noiseless) on %u threads\n", n, n,
                                o->jobs ? o->jobs : ex::default_jobs());
    const auto progress = [&](std::size_t i, std::size_t done, std::size_t total) {
      if (!o->quiet) std::fprintf(stderr, "  [%zu/%zu] %s\n", done, total, flights[i].name.c_str());
    };
    const std::vector<ex::RunResult> results = ex::run_scenarios(flights, o->jobs, progress);
    std::vector<ex::Table1Measured> measured;
    std::vector<ex::ReproductionCheck> checks;
    for (std::size_t i = 0; i < flights.size(); ++i) {
      ex::write_run_results(o->out + "/" + flights[i].name, flights[i], results[i].log, results[i].summary,
                            !o->no_timing);
    }
    for (std::size_t i = 0; i < n; ++i) {
      measured.push_back({&rows[i], &results[i].summary});
      const bool abrupt = flights[i].fault_shape == ex::FaultShape::kAbrupt;
      const std::vector<ex::ReproductionCheck> c =
          ex::check_reproduction(rows[i], abrupt, results[i].summary, results[n + i].summary);
      checks.insert(checks.end(), c.begin(), c.end());
    }
    const std::string md = ex::table1_markdown(measured);
    ex::write_files_atomically(o->out, {{"table1.csv", ex::table1_csv(measured)}, {"table1.md", md}});
    if (!o->quiet) {
      std::printf("\n%s\n", md.c_str());
      std::printf("Observer (convergence after onset; RMS estimation error after convergence / fault size):\n");
      for (std::size_t i = 0; i < n; ++i) {
        const ex::ObserverMetrics& a = results[i].summary.observer;
        const ex::ObserverMetrics& b = results[n + i].summary.observer;
        auto conv = [](const ex::ObserverMetrics& m) {
          char buf[32];
          if (m.convergence_time < 0) return std::string("did not settle");
          std::snprintf(buf, sizeof buf, "%.3f s", m.convergence_time);
          return std::string(buf);
        };
        auto pct = [](double r) {
          char buf[32];
          if (r < 0) return std::string("   n/a");
          std::snprintf(buf, sizeof buf, "%5.2f %%", 100.0 * r);
          return std::string(buf);
        };
        std::printf("  %-22s default noise: convergence %-14s error %s | noise off: convergence %-9s error %s\n",
                    rows[i].scenario.c_str(), conv(a).c_str(), pct(a.rms_error_ratio).c_str(),
                    conv(b).c_str(), pct(b.rms_error_ratio).c_str());
      }
      std::printf("\nWhat the reproduction must show (issue 4):\n%s", ex::format_checks(checks).c_str());
      std::size_t failed = 0;
      for (const ex::ReproductionCheck& c : checks) failed += c.pass ? 0 : 1;
      if (failed > 0) {
        std::printf("%zu of %zu checks not met; the reasons and the evidence are in README.md, section\n"
                    "\"Reproducing the paper: where the simulation differs\".\n", failed, checks.size());
      }
      std::printf("\nresults in %s/\n", o->out.c_str());
    }
    exit_code = 0;
  });
}

}  // namespace supertwist::cli
