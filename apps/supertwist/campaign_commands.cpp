// `supertwist compare` (every controller on the same flights) and `supertwist sweep` (Monte
// Carlo campaigns on threads, shards and MPI ranks).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "supertwist/commands.hpp"
#include "supertwist/experiment/campaign.hpp"
#include "supertwist/experiment/output_lock.hpp"
#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/table1.hpp"
#include "supertwist/mpi_session.hpp"
#include "supertwist/record/number_format.hpp"

namespace supertwist::cli {

namespace ex = supertwist::experiment;

namespace {

/// Progress on stderr: a redrawn bar on a terminal, a line per 10 % otherwise.
class Progress {
 public:
  Progress(std::size_t total, bool quiet, const char* what)
      : total_(total),
        quiet_(quiet),
        what_(what),
        tty_(::isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()) {}
  void update(std::size_t done) {
    if (quiet_ || total_ == 0) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double left =
        done > 0 ? elapsed * static_cast<double>(total_ - done) / static_cast<double>(done) : 0.0;
    if (tty_) {
      if (done != total_ && elapsed - last_draw_ < 0.1) return;
      last_draw_ = elapsed;
      const int width = 30;
      const int fill =
          static_cast<int>(width * static_cast<double>(done) / static_cast<double>(total_));
      std::fprintf(stderr, "\r  [%s%s] %zu/%zu %s  %.1f s elapsed  ~%.1f s left ",
                   std::string(static_cast<std::size_t>(fill), '=').c_str(),
                   std::string(static_cast<std::size_t>(width - fill), ' ').c_str(), done, total_,
                   what_, elapsed, left);
      if (done == total_) std::fprintf(stderr, "\n");
    } else {
      const std::size_t decile = done * 10 / total_;
      if (decile == last_decile_ && done != total_) return;
      last_decile_ = decile;
      std::fprintf(stderr, "  %zu/%zu %s, %.1f s elapsed, ~%.1f s left\n", done, total_, what_,
                   elapsed, left);
    }
  }

 private:
  std::size_t total_;
  bool quiet_;
  const char* what_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  double last_draw_ = -1.0;
  std::size_t last_decile_ = 0;
};

control::ControllerKind parse_kind(const std::string& name) {
  for (control::ControllerKind k :
       {control::ControllerKind::kStcSto, control::ControllerKind::kStcOnly,
        control::ControllerKind::kCascadedPid, control::ControllerKind::kInertialSto}) {
    if (name == control::controller_kind_name(k)) return k;
  }
  throw CLI::ValidationError(
      "--controllers",
      "'" + name + "' is not one of stc-sto, stc-only, cascaded-pid, inertial-sto");
}

std::string fmt(double v, const char* f = "%.4f") {
  if (v < 0) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// The fault alarm of one flight, for comparison.md: "n/a" (no observer, or off), or the
/// detection delay ("detected 0.27 s", "not detected", "no fault") and the false alarms.
std::string alarm_cell(const ex::Summary& s) {
  if (!s.alarm) return "n/a";
  std::string out = s.alarm->detection_delay_s
                        ? "detected " + fmt(*s.alarm->detection_delay_s, "%.2f") + " s"
                    : s.observer.windows.empty() ? std::string("no fault")
                                                 : std::string("not detected");
  out += ", " + std::to_string(s.alarm->false_alarms) + " false";
  return out;
}

/// The thrust-margin failsafe of one flight: "n/a", "-", or "at 22.30 s (thrust_margin)".
std::string failsafe_cell(const ex::Summary& s) {
  if (!s.failsafe) return "n/a";
  if (!s.failsafe->triggered_s) return "-";
  return "at " + fmt(*s.failsafe->triggered_s, "%.2f") + " s (" + s.failsafe->reason + ")";
}

struct CompareOptions {
  std::vector<std::string> scenarios;
  std::vector<std::string> controllers{"stc-sto", "stc-only", "cascaded-pid", "inertial-sto"};
  std::string out;
  unsigned jobs = 0;
  bool quiet = false;
  bool no_timing = false;
  bool no_figures = false;
  bool no_logs = false;
};

struct SweepOptions {
  std::string campaign;
  std::string out;
  unsigned jobs = 0;
  std::size_t lockstep = ex::LockstepFlights::kDefaultWidth;
  std::string shard;
  bool quiet = false;
  std::size_t run = 0;  ///< with --run: the one run to fly again
  bool print_scenario = false;
  bool no_timing = false;
};

/// "0-3, 7, 9-12": a sorted index list as ranges.
std::string index_ranges(const std::vector<std::size_t>& v) {
  std::string out;
  for (std::size_t a = 0; a < v.size();) {
    std::size_t b = a;
    while (b + 1 < v.size() && v[b + 1] == v[b] + 1) ++b;
    out += (out.empty() ? "" : ", ") + std::to_string(v[a]) +
           (b > a ? "-" + std::to_string(v[b]) : "");
    a = b + 1;
  }
  return out;
}

/// --shard K/N: two decimal integers (digits only: no sign, space or exponent), 0 <= K < N and N
/// at most the largest run count.
void parse_shard(const std::string& text, std::size_t& k, std::size_t& n) {
  const auto digits = [](const std::string& t, std::size_t& v) {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos)
      return false;
    v = std::stoul(t);
    return true;
  };
  const std::size_t slash = text.find('/');
  const bool ok = slash != std::string::npos && digits(text.substr(0, slash), k) &&
                  digits(text.substr(slash + 1), n) && n >= 1 && n <= 100000000 && k < n;
  if (!ok) {
    throw CLI::ValidationError(
        "--shard", "'" + text + "' must be K/N with 0 <= K < N <= 100000000 (digits only)");
  }
}

/// `sweep CAMPAIGN --run I`: run I alone, exactly as the campaign flies it (same sample, same
/// seed), with the full results of `supertwist run`, or its resolved scenario on stdout. Returns
/// the exit status, as `run` gives it (3 when the flight crashed).
int fly_one_run(const SweepOptions& o, const ex::Campaign& c) {
  if (o.run >= c.runs) {
    throw CLI::ValidationError("--run", std::to_string(o.run) + " is not a run of " + o.campaign +
                                            " (it has runs 0-" + std::to_string(c.runs - 1) + ")");
  }
  const ex::Scenario s =
      ex::scenario_for(c, ex::sample_run(c, o.run));  // an invalid sample: exit 2
  if (o.print_scenario) {
    const std::string yaml = ex::emit_scenario(s);
    std::fwrite(yaml.data(), 1, yaml.size(), stdout);
    if (o.out.empty()) return kExitOk;
  }
  const ex::OutputLock lock = ex::OutputLock::exclusive(o.out);
  ex::StreamedLogFile log(o.out);
  if (!o.quiet)
    std::fprintf(stderr, "flying run %zu of campaign %s (%.0f s)...\n", o.run, c.name.c_str(),
                 s.config.duration_s);
  const ex::RunResult r = ex::run_scenario(s, {&log});
  ex::write_run_results(log, s, r.summary, !o.no_timing);
  if (!o.quiet && !o.print_scenario) {
    print_run_summary(r.summary);
    std::printf(
        "  results in %s/ (log.csv, summary.json, scenario.yaml: supertwist run %s/scenario.yaml "
        "flies it again)\n",
        o.out.c_str(), o.out.c_str());
  }
  return r.summary.crash ? kExitCrashed : kExitOk;
}

}  // namespace

void register_compare(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Fly every controller (stc-sto: the paper; stc-only; cascaded-pid: PX4's position "
      "controller;\n"
      "inertial-sto: a 3-axis inertial-frame observer, Remark 2) on the same flights, simulator "
      "and\n"
      "inner loop. Writes DIR/comparison.md, DIR/comparison.csv and DIR/<scenario>/<controller>/.");
  cmd->add_option("scenarios", o->scenarios, "Scenario files (default: the paper's four flights)");
  cmd->add_option("--out,-o", o->out, "Output directory")->required();
  cmd->add_option("--controllers", o->controllers, "Controllers to fly (default: all four)")
      ->delimiter(',');
  cmd->add_option("--jobs,-j", o->jobs, "Parallel flights (0: all cores)")
      ->check(CLI::Range(0u, 1024u));
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->add_flag("--no-timing", o->no_timing, "Leave wall-clock figures out of the summaries");
  cmd->add_flag("--no-figures", o->no_figures, "Do not draw DIR/figures/compare_<scenario>.png");
  cmd->add_flag(
      "--no-logs", o->no_logs,
      "Do not write the flights' log.csv (about 7 MB per 60 s flight; the summaries and the\n"
      "comparison tables are still written). The figures are drawn from the logs, so they are\n"
      "skipped too");
  cmd->callback([o, &exit_code]() {
    std::vector<control::ControllerKind> kinds;
    for (const std::string& c : o->controllers) {
      const control::ControllerKind k = parse_kind(c);
      for (control::ControllerKind seen : kinds) {
        if (seen == k) throw CLI::ValidationError("--controllers", "'" + c + "' is given twice");
      }
      kinds.push_back(k);
    }
    std::vector<ex::Scenario> base;
    if (o->scenarios.empty()) {
      for (const std::string& n : ex::paper_scenario_names()) {
        base.push_back(
            ex::parse_scenario(ex::embedded_scenario_text(n), "scenarios/paper/" + n + ".yaml"));
      }
    } else {
      for (const std::string& f : o->scenarios) base.push_back(ex::load_scenario(f));
      // Results go to DIR/<name>/: two scenarios of one name would overwrite each other.
      for (std::size_t i = 0; i < base.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j) {
          if (base[i].name == base[j].name) {
            throw CLI::ValidationError("scenarios", o->scenarios[j] + " and " + o->scenarios[i] +
                                                        " have the same name '" + base[i].name +
                                                        "' (their results would share " + o->out +
                                                        "/" + base[i].name + "/)");
          }
        }
      }
    }
    std::vector<ex::Scenario> flights;
    for (const ex::Scenario& s : base) {
      for (control::ControllerKind k : kinds) {
        ex::Scenario v = s;
        v.config.controller_kind = k;
        flights.push_back(v);
      }
    }
    ex::ensure_directory(o->out);
    const ex::OutputLock lock = ex::OutputLock::exclusive(o->out);
    // Each flight's log.csv is streamed to its folder as it flies (memory does not grow with the
    // flights' length), or dropped with --no-logs.
    std::vector<std::unique_ptr<ex::StreamedLogFile>> logs;
    std::vector<ex::LogOutput> outputs;
    for (const ex::Scenario& s : flights) {
      if (o->no_logs) {
        outputs.push_back({nullptr, false});
        continue;
      }
      logs.push_back(std::make_unique<ex::StreamedLogFile>(
          o->out + "/" + s.name + "/" + control::controller_kind_name(s.config.controller_kind)));
      outputs.push_back({logs.back().get()});
    }
    Progress bar(flights.size(), o->quiet, "flights");
    const std::vector<ex::RunResult> results = ex::run_scenarios(
        flights, o->jobs, [&](std::size_t, std::size_t done, std::size_t) { bar.update(done); },
        outputs);
    std::string names;
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      names += (k == 0                  ? ""
                : k + 1 == kinds.size() ? " and "
                                        : ", ") +
               std::string(control::controller_kind_name(kinds[k]));
    }
    std::string md =
        (kinds.size() == 1 ? names + " alone on the flights" : names + " on the same flights") +
        " (RMS errors [m] per phase; observer RMS error / fault size)\n\n";
    std::vector<std::string> crashed;
    std::string csv =
        "scenario,controller,phase_t0,phase_t1,rms_ez,rms_e,max_abs_ez,observer_rms_error_ratio,"
        "crashed,landed,detection_delay,false_alarms,failsafe_time\n";
    for (std::size_t i = 0; i < flights.size(); ++i) {
      const ex::Scenario& s = flights[i];
      const char* kind = control::controller_kind_name(s.config.controller_kind);
      if (o->no_logs) {
        ex::write_run_results(o->out + "/" + s.name + "/" + kind, s, results[i].log,
                              results[i].summary, !o->no_timing, false);
      } else {
        ex::write_run_results(*logs[i], s, results[i].summary, !o->no_timing);
      }
      const ex::Summary& sum = results[i].summary;
      if (sum.crash)
        crashed.push_back(s.name + "/" + kind + " at " + fmt(sum.crash->time_s, "%.2f") + " s (" +
                          sum.crash->reason + ")");
      if (i % kinds.size() == 0) {
        md += "### " + s.name + "\n\n| controller |";
        for (const ex::PhaseMetrics& p : sum.phases)
          md += " e_z " + record::format_number(p.t0) + "-" + record::format_number(p.t1) + " s |";
        for (const ex::PhaseMetrics& p : sum.phases)
          md += " 3-D " + record::format_number(p.t0) + "-" + record::format_number(p.t1) + " s |";
        md += " observer error | alarm | failsafe |\n|---|";
        for (std::size_t k = 0; k < 2 * sum.phases.size() + 3; ++k) md += "---|";
        md += "\n";
      }
      md += std::string("| ") + kind +
            (sum.crash ? " (CRASHED at " + fmt(sum.crash->time_s, "%.2f") + " s)" : "") + " |";
      for (const ex::PhaseMetrics& p : sum.phases)
        md += " " + (p.samples ? fmt(p.rms_ez) : std::string("not flown")) + " |";
      for (const ex::PhaseMetrics& p : sum.phases)
        md += " " + (p.samples ? fmt(p.rms_e) : std::string("not flown")) + " |";
      const ex::ObserverMetrics& ob = sum.observer;
      const double r = ob.rms_error_ratio ? *ob.rms_error_ratio
                       : (!ob.windows.empty() && ob.rms_error_window_N && ob.windows[0].size_N > 0)
                           ? *ob.rms_error_window_N / ob.windows[0].size_N
                           : -1.0;
      md += " " + (r < 0 ? std::string("n/a") : fmt(100.0 * r, "%.1f %%")) + " | " +
            alarm_cell(sum) + " | " + failsafe_cell(sum) + " |\n";
      if ((i + 1) % kinds.size() == 0) md += "\n";
      for (const ex::PhaseMetrics& p : sum.phases) {
        csv += s.name + "," + kind + "," + record::format_number(p.t0) + "," +
               record::format_number(p.t1) + "," +
               (p.samples ? record::format_number(p.rms_ez) : std::string()) + "," +
               (p.samples ? record::format_number(p.rms_e) : std::string()) + "," +
               (p.samples ? record::format_number(p.max_abs_ez) : std::string()) + "," +
               (r < 0 ? std::string() : record::format_number(r)) + "," + (sum.crash ? "1" : "0") +
               "," + (sum.landing ? "1" : "0") + "," +
               (sum.alarm && sum.alarm->detection_delay_s
                    ? record::format_number(*sum.alarm->detection_delay_s)
                    : std::string()) +
               "," + (sum.alarm ? std::to_string(sum.alarm->false_alarms) : std::string()) + "," +
               (sum.failsafe && sum.failsafe->triggered_s
                    ? record::format_number(*sum.failsafe->triggered_s)
                    : std::string()) +
               "\n";
      }
    }
    md +=
        "Observer error: after convergence for an abrupt fault whose estimate converged (the ±5 % "
        "criterion),\nelse over the whole fault window.\n";
    if (!crashed.empty()) {
      md += "A crashed flight's phases after the crash are not flown.\n";
      md += "\n**" + std::to_string(crashed.size()) + " of " + std::to_string(flights.size()) +
            " flights crashed:** ";
      for (std::size_t k = 0; k < crashed.size(); ++k) md += (k ? "; " : "") + crashed[k];
      md += ".\n";
    }
    ex::write_files_atomically(o->out, {{"comparison.csv", csv}, {"comparison.md", md}});
    if (!o->quiet) std::printf("%s\n", md.c_str());
    if (o->no_logs && !o->no_figures) {
      if (!o->quiet)
        std::printf(
            "figures: not drawn (they are drawn from the logs, and --no-logs wrote none)\n");
    } else if (!o->no_figures) {  // a missing matplotlib is reported, not fatal: the tables are
                                  // written
      const PlotOutcome figures = draw_figures(o->out, "", o->quiet);
      if (!figures.ok)
        std::fprintf(stderr, "supertwist compare: figures skipped: %s\n", figures.message.c_str());
    }
    if (!o->quiet) std::printf("results in %s/\n", o->out.c_str());
    // Crashes are results here, not errors: they are counted in the table and the line below.
    if (!crashed.empty()) {
      std::fprintf(stderr, "supertwist compare: %zu of %zu flights crashed (see comparison.md)\n",
                   crashed.size(), flights.size());
    }
    exit_code = kExitOk;
  });
}

void register_sweep(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Run a Monte Carlo campaign: a base scenario plus distributions over any scenario field\n"
      "(see README 'Campaigns'). Writes DIR/runs.csv (one row per run: sampled values, metrics),\n"
      "DIR/aggregate.{csv,md} (mean, p50, p95, max, failures per metric; with a grid, then a\n"
      "table per grid cell, also DIR/cells.csv) and DIR/runs/ (one file\n"
      "per finished run: re-running the same command resumes; raising runs: in the campaign file\n"
      "flies only the new runs, lowering it keeps the other runs' files). Run i is the same\n"
      "whatever the number of jobs, shards or MPI ranks: mpirun -n P supertwist sweep ... (MPI\n"
      "builds; as root, mpirun needs --allow-run-as-root). `--run I --out RUNDIR` flies run I\n"
      "alone with the full results of `supertwist run`. Figures: supertwist plot DIR.");
  cmd->add_option("campaign", o->campaign, "Campaign file (YAML); base: is relative to its folder")
      ->required();
  cmd->add_option("--out,-o", o->out,
                  "Output directory (required; with --run: run I's results directory,\noptional "
                  "with --print-scenario)");
  const unsigned cores = ex::default_jobs();
  cmd->add_option("--jobs,-j", o->jobs,
                  "Worker threads; default 0: all cores (" + std::to_string(cores) +
                      " here), or 1 per rank under MPI")
      ->default_val(0u)
      ->check(CLI::Range(0u, 1024u));
  cmd->add_option("--lockstep", o->lockstep,
                  "Flights each thread flies side by side, one physics tick at a time, their\n"
                  "plants stepped together across SIMD lanes (1: one after the other); every\n"
                  "run's results are the same bit for bit whatever it is")
      ->default_val(ex::LockstepFlights::kDefaultWidth)
      ->check(CLI::Range(std::size_t{1}, std::size_t{64}));
  CLI::Option* shard =
      cmd->add_option("--shard", o->shard, "K/N: run only runs i with i % N == K (0 <= K < N)");
  CLI::Option* run = cmd->add_option(
      "--run", o->run,
      "Fly run I alone, exactly as the campaign does (same sample and seed), and write\n"
      "log.csv, summary.json and scenario.yaml to --out, as `supertwist run` does");
  // Digits only: CLI11 reads "-1" as 2^64 - 1 and lets a leading space through.
  run->check(CLI::Validator(
      [](std::string& v) {
        if (!v.empty() && v.size() <= 9 && v.find_first_not_of("0123456789") == std::string::npos)
          return std::string();
        return "'" + v + "' is not a run index (digits only, below 1000000000)";
      },
      ""));
  run->excludes(shard)->type_name("I");
  cmd->add_flag("--print-scenario", o->print_scenario,
                "With --run: print run I's resolved scenario (YAML) on stdout")
      ->needs(run);
  cmd->add_flag("--no-timing", o->no_timing,
                "With --run: leave wall-clock figures out of summary.json")
      ->needs(run);
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->callback([o, run, &exit_code]() {
    if (o->out.empty() && !o->print_scenario) throw CLI::RequiredError("--out");
    if (run->count() > 0) {
      exit_code = fly_one_run(*o, ex::load_campaign(o->campaign));
      return;
    }
    std::size_t shard_k = 0, shard_n = 1;
    if (!o->shard.empty()) parse_shard(o->shard, shard_k, shard_n);
    const ex::Campaign c = ex::load_campaign(o->campaign);
    MpiSession mpi;
    const std::size_t rank = static_cast<std::size_t>(mpi.rank()),
                      ranks = static_cast<std::size_t>(mpi.size());
    const bool root = rank == 0;
    const bool quiet = o->quiet || !root;
    // Shards and ranks of this campaign may share DIR; any other writer is refused.
    const ex::OutputLock lock =
        ex::OutputLock::campaign(o->out, [&] { ex::prepare_campaign_dir(o->out, c); });
    // Constant memory and time per run, however many: no list of the runs, one bit per run for
    // those already done (one pass over DIR/runs/).
    const ex::RunSelection sel{shard_k, shard_n, rank, ranks};
    const std::vector<bool> done_before = ex::completed_run_set(o->out, c);
    std::size_t owned = 0, todo = 0;
    for (std::size_t i = sel.next(0, c.runs); i < c.runs; i = sel.next(i + 1, c.runs)) {
      ++owned;
      todo += done_before[i] ? 0 : 1;
    }
    const unsigned jobs = o->jobs != 0 ? o->jobs : (mpi.active() ? 1u : ex::default_jobs());
    if (!quiet) {
      std::fprintf(stderr,
                   "campaign %s: %zu runs%s; %zu to fly here (%zu already done) on %u thread%s%s\n",
                   c.name.c_str(), c.runs, shard_n > 1 ? (" (shard " + o->shard + ")").c_str() : "",
                   todo, owned - todo, jobs, jobs == 1 ? "" : "s",
                   mpi.active() ? (" x " + std::to_string(ranks) + " MPI ranks").c_str() : "");
    }
    const auto t0 = std::chrono::steady_clock::now();
    Progress bar(todo, quiet, "runs");
    // Under MPI the rows also travel to rank 0 (nodes need not share a file system).
    const bool gather = mpi.active() && ranks > 1;
    std::string gathered;
    std::size_t flown_here = 0;
    const std::size_t flown = ex::run_campaign(
        o->out, c, sel, done_before, jobs,
        [&](const ex::RunRow& r) {
          bar.update(++flown_here);
          if (gather) gathered += ex::runs_csv_row(c, r);
        },
        o->lockstep);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (gather) {
      // Rank 0 writes the rows it does not have.
      const std::string all = mpi.gather_text(gathered);
      if (root) {
        std::istringstream in(all);
        for (std::string line; std::getline(in, line);) {
          ex::RunRow r;
          if (ex::parse_runs_csv_row(c, line, r) && !done_before[r.sample.index])
            ex::write_completed_run(o->out, c, r);
        }
      }
    }
    if (root) {
      ex::CampaignCounts k;
      const std::size_t missing = ex::finalize_campaign(o->out, c, &k);
      const std::vector<std::size_t> beyond = ex::runs_beyond(o->out, c);
      if (!o->quiet) {
        std::fprintf(
            stderr, "%zu runs flown in %.2f s (%.1f flights/s, %.1f flights/s per core)\n", flown,
            wall, wall > 0 ? static_cast<double>(flown) / wall : 0.0,
            wall > 0 ? static_cast<double>(flown) / wall / static_cast<double>(jobs * ranks) : 0.0);
        if (missing == 0) {
          std::ifstream agg(o->out + "/aggregate.md");
          std::error_code ec;
          const bool cells = std::filesystem::exists(o->out + "/cells.csv", ec);
          std::printf(
              "%s\nresults in %s/ (runs.csv, aggregate.csv, aggregate.md%s); figures: supertwist "
              "plot %s\n",
              std::string((std::istreambuf_iterator<char>(agg)), std::istreambuf_iterator<char>())
                  .c_str(),
              o->out.c_str(), cells ? ", cells.csv" : "", o->out.c_str());
          if (!beyond.empty()) {
            std::printf(
                "runs.csv and the aggregate cover runs 0-%zu (runs: %zu); %zu finished run%s "
                "beyond that (%s) %s kept "
                "in %s/runs/, left out, not deleted: raise runs: to count them again\n",
                c.runs - 1, c.runs, beyond.size(), beyond.size() == 1 ? "" : "s",
                index_ranges(beyond).c_str(), beyond.size() == 1 ? "is" : "are", o->out.c_str());
          }
          if (k.crashed + k.diverged_only > 0) {
            std::printf(
                "\n%zu of %zu runs CRASHED, %zu more diverged without crashing (max |e| > 2 m): "
                "the runs.csv\n"
                "columns crashed and diverged say which.\n",
                k.crashed, c.runs, k.diverged_only);
          }
        } else {
          std::printf(
              "%zu of %zu runs still missing (other shards); run again without --shard to gather\n",
              missing, c.runs);
        }
      }
    }
    exit_code = kExitOk;  // crashed runs are results: counted above and in runs.csv
  });
}

}  // namespace supertwist::cli
