// `supertwist run` and `supertwist paper`: the experiment runner; `paper` also draws
// the figures and writes report.md.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "supertwist/commands.hpp"
#include "supertwist/experiment/output_lock.hpp"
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
  std::string setpoint;  ///< "" (the scenario's), "rates" or "attitude"
  bool quiet = false;
  bool no_timing = false;
};

/// `--setpoint rates|attitude`: overrides the scenario's `setpoint` key.
CLI::Option* add_setpoint_option(CLI::App* cmd, std::string& out) {
  return cmd
      ->add_option(
          "--setpoint", out,
          "What the controller sends to the simulated vehicle, overriding the scenario's\n"
          "`setpoint` key: rates (thrust + body rates, the default) or attitude (thrust +\n"
          "attitude, flown by a PX4-like attitude controller)")
      ->check(CLI::IsMember({"rates", "attitude"}));
}

void apply_setpoint(const std::string& setpoint, ex::Scenario& s) {
  if (setpoint == "rates") s.config.setpoint = ex::SetpointInterface::kRates;
  if (setpoint == "attitude") s.config.setpoint = ex::SetpointInterface::kAttitude;
}

std::string fmtd(const char* f, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// "hit the ground (z = -0.004 m, vz = -4.21 m/s)"
std::string crash_text(const ex::CrashInfo& c) {
  std::string t = c.reason;
  if (c.impact_speed_mps) {
    t += " at " + fmtd("%.2f", *c.impact_speed_mps) + " m/s, tilted " +
         fmtd("%.0f", *c.impact_tilt_rad * 180.0 / kPi) + " deg";
  }
  if (std::isfinite(c.z_m))
    t += " (z = " + fmtd("%.3f", c.z_m) + " m, vz = " + fmtd("%.2f", c.vz_mps) + " m/s)";
  return t;
}

std::string landing_text(const ex::LandingInfo& l) {
  return "LANDED at " + fmtd("%.2f", l.time_s) + " s, touching down at " +
         fmtd("%.2f", l.speed_mps) + " m/s, tilted " + fmtd("%.0f", l.tilt_rad * 180.0 / kPi) +
         " deg, before the mission's end";
}

/// One fault window's observer figures, for a person: abrupt "converged 1.510 s after onset" or
/// "not converged", gradual "n/a (gradual onset: tracked from the start)", and the error.
std::string window_text(const ex::FaultWindowMetrics& w,
                        const std::optional<ex::CrashInfo>& crash) {
  std::string t = std::string(ex::to_string(w.onset_kind)) + " onset";
  if (w.onset_kind == ex::OnsetKind::kAbrupt) {
    if (w.convergence_time) {
      t += ": converged " + fmtd("%.3f", *w.convergence_time) + " s after onset";
    } else if (crash && crash->time_s < w.horizon) {
      t += ": not converged (the flight crashed before " + fmtd("%g", w.horizon) + " s)";
    } else {
      t += ": not converged (the 0.25 s mean error did not stay within 5 % of the fault, for at "
           "least 2 s and as long as it took to get there, before " +
           fmtd("%g", w.horizon) + " s)";
    }
  } else {
    t += ": convergence n/a (gradual onset: tracked from the start)";
  }
  if (w.rms_error_N && w.size_N > 0) {
    t +=
        std::string(w.onset_kind == ex::OnsetKind::kAbrupt ? ", then RMS error " : ", RMS error ") +
        fmtd("%.4f", *w.rms_error_N) + " N (" + fmtd("%.1f", 100.0 * *w.rms_error_N / w.size_N) +
        " % of the " + fmtd("%.3f", w.size_N) + " N fault)";
  } else if (w.size_N <= 0) {
    t += " (the fault never reached its plateau)";
  }
  return t;
}
}  // namespace

void print_run_summary(const ex::Summary& s) {
  std::printf(
      "%s: %zu rows, %s\n", s.scenario.c_str(), s.rows,
      s.crash
          ? ("CRASHED at " + fmtd("%.2f", s.crash->time_s) + " s: " + crash_text(*s.crash)).c_str()
      : s.landing                               ? landing_text(*s.landing).c_str()
      : s.status == ex::FlightStatus::kNotFlown ? ("not flown: " + s.failure).c_str()
                                                : "flight completed");
  if (s.calibration) {
    const control::HoverCalibrationResult& c = *s.calibration;
    std::printf("  hover calibration (%.2f s): %s %.4f, configured %.4f (%+.1f %%)\n", c.seconds,
                c.accepted ? "hover thrust" : "refused", c.hover_thrust, c.configured,
                100.0 * c.deviation);
  }
  std::printf("  %-12s %10s %10s %12s\n", "phase [s]", "rms_ez [m]", "rms_e [m]", "max|ez| [m]");
  for (const ex::PhaseMetrics& p : s.phases) {
    if (p.samples == 0) {
      std::printf("  %5.1f-%-6.1f %10s\n", p.t0, p.t1, "not flown");
    } else {
      std::printf("  %5.1f-%-6.1f %10.4f %10.4f %12.4f\n", p.t0, p.t1, p.rms_ez, p.rms_e,
                  p.max_abs_ez);
    }
  }
  for (const ex::FaultWindowMetrics& w : s.observer.windows) {
    std::printf("  observer, fault %g-%g s, %s\n", w.onset, w.end, window_text(w, s.crash).c_str());
  }
  if (!s.observer.windows.empty() && s.observer.rms_error_window_N) {
    std::printf("  observer RMS error over the whole fault window%s: %.4f N\n",
                s.observer.windows.size() > 1 ? "s" : "", *s.observer.rms_error_window_N);
  }
  std::printf("  %.3f s wall time, %.0fx real time\n", s.wall_time_s, s.real_time_factor);
}

void register_run(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Fly one scenario in the simulator and write its results:\n"
      "  DIR/log.csv       one row per controller step (docs/design.md columns)\n"
      "  DIR/summary.json  per-phase RMS errors, observer convergence, timing\n"
      "  DIR/scenario.yaml the fully resolved scenario (re-runnable, byte for byte)\n"
      "A crashed flight (the vehicle hit the ground z = 0, tipped over or diverged)\n"
      "still writes its results, and exits 3. A refused hover calibration\n"
      "(thrust.calibrate_hover) writes them with status not_flown, and exits 1.");
  cmd->footer(kExitStatusHelp);
  cmd->add_option("scenario", o->scenario, "Scenario file (YAML); see README 'Writing a scenario'")
      ->required();
  cmd->add_option("--out,-o", o->out,
                  "Output directory (created if needed; only the three files are replaced)")
      ->required();
  add_setpoint_option(cmd, o->setpoint);
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->add_flag("--no-timing", o->no_timing,
                "Leave wall time and real-time factor out of summary.json, so every output byte\n"
                "depends on the scenario alone");
  cmd->callback([o, &exit_code]() {
    ex::Scenario s = ex::load_scenario(o->scenario);  // ScenarioError -> exit 2, nothing written
    apply_setpoint(o->setpoint, s);                   // written into scenario.yaml as flown
    const ex::OutputLock lock = ex::OutputLock::exclusive(o->out);  // no other writer meanwhile
    // log.csv is streamed to a temporary in --out while flying (constant memory at any duration)
    // and put in place with the other two files at the end.
    ex::StreamedLogFile log(o->out);
    if (!o->quiet)
      std::fprintf(stderr, "flying %s (%.0f s)...\n", s.name.c_str(), s.config.duration_s);
    const ex::RunResult r = ex::run_scenario(s, {&log});
    ex::write_run_results(log, s, r.summary, !o->no_timing);
    if (!o->quiet) {
      print_run_summary(r.summary);
      std::printf("  results in %s/\n", o->out.c_str());
    }
    if (r.summary.crash) {
      std::fprintf(stderr, "supertwist run: %s CRASHED at %.2f s: %s (exit 3)\n", s.name.c_str(),
                   r.summary.crash->time_s, crash_text(*r.summary.crash).c_str());
    }
    const bool refused = !r.summary.crash && r.summary.status == ex::FlightStatus::kNotFlown;
    if (refused) {
      std::fprintf(stderr, "supertwist run: %s not flown: %s (exit 1)\n", s.name.c_str(),
                   r.summary.failure.c_str());
    }
    if (r.summary.landing) {
      std::fprintf(stderr, "supertwist run: %s %s (exit 1)\n", s.name.c_str(),
                   landing_text(*r.summary.landing).c_str());
    }
    exit_code = r.summary.crash                ? kExitCrashed
                : refused || r.summary.landing ? kExitFailed
                                               : kExitOk;
  });
}

struct PaperOptions {
  std::string out = "out/paper";
  std::string setpoint;  ///< "" (the scenarios'), "rates" or "attitude"
  unsigned jobs = 0;
  bool quiet = false;
  bool no_timing = false;
  bool no_figures = false;
};

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string vec3(const Vec3& v, const char* f = "%.4g") {
  return "[" + fmt(f, v.x()) + ", " + fmt(f, v.y()) + ", " + fmt(f, v.z()) + "]";
}

const char* fault_type_name(fault::FaultType t) {
  switch (t) {
    case fault::FaultType::kAdditive:
      return "additive";
    case fault::FaultType::kEffectiveness:
      return "effectiveness";
    default:
      return "none";
  }
}

/// Convergence of a flight's observer, for a person: "1.510 s", "not converged", or for gradual
/// faults "n/a (gradual onset: tracked from the start)".
std::string conv_text(const ex::ObserverMetrics& m) {
  if (!m.has_abrupt())
    return m.windows.empty() ? "n/a (no fault)" : "n/a (gradual onset: tracked from the start)";
  return m.convergence_time ? fmt("%.3f s", *m.convergence_time) : std::string("not converged");
}
std::string pct_text(const std::optional<double>& v) {
  return v ? fmt("%.2f %%", 100.0 * *v) : std::string("n/a");
}
/// The estimation error / fault size: after convergence (abrupt) or over the window (gradual);
/// where that is undefined (not converged), the whole window's, said so.
std::string error_text(const ex::ObserverMetrics& m) {
  if (m.rms_error_ratio) return pct_text(m.rms_error_ratio);
  const double size = m.windows.empty() ? 0.0 : m.windows[0].size_N;
  if (m.rms_error_window_N && size > 0)
    return "n/a (over the whole window: " + pct_text(*m.rms_error_window_N / size) + ")";
  return "n/a";
}

/// DIR/report.md: Table I measured vs paper, the reproduction checks, the observer figures, the
/// figures (relative links; only those that exist) and the run's parameters, on one page.
std::string paper_report(const std::string& out, const std::vector<ex::Table1Row>& rows,
                         const std::vector<ex::Scenario>& flights,
                         const std::vector<ex::RunResult>& results, const std::string& table_md,
                         const std::string& adaptive_md,
                         const std::vector<ex::ReproductionCheck>& checks,
                         const PlotOutcome* figures) {
  namespace fs = std::filesystem;
  const std::size_t n = rows.size();
  std::ostringstream r;
  r << "# supertwist: reproduction of the paper's Section IV in simulation\n\n"
    << "Generated by `supertwist paper` (supertwist " SUPERTWIST_VERSION
       "). The paper's four 60 s flights "
       "(Fig. 2, Table I) flown in the 6-DOF simulator with the shipped scenarios "
       "(`scenarios/paper/`); "
       "each also flown with all sensor noise off (`*_noiseless/`) for the observer-accuracy "
       "check. "
       "Every flight's log, summary and resolved scenario are in its folder.\n\n";
  if (!flights.empty() && flights[0].config.setpoint != ex::SetpointInterface::kRates) {
    r << "Setpoints: **" << ex::setpoint_interface_name(flights[0].config.setpoint)
      << "** (`--setpoint`): the controller's thrust and attitude Phi_d are flown by a PX4-like "
         "attitude controller in front of the rate loop, instead of its body rates.\n\n";
  }

  r << "## Table I: RMS altitude error [m], measured (paper)\n\n" << table_md << "\n";
  r << "## The same flights with the adaptive observer\n\nEach flight also flown with "
       "`observer: {design: adaptive}` (`*_adaptive/`, noise off: `*_noiseless_adaptive/`); the "
       "paper's design in parentheses.\n\n"
    << adaptive_md << "\n";

  r << "## Reproduction checks\n\nA measurement (MEAS) is a bound the paper states that its "
       "observer does not meet in this simulator, for the reason given; it is not counted as a "
       "check.\n\n| result | observer | scenario | check | measured | bound |\n| --- | --- | --- "
       "| --- | ---: | ---: |\n";
  const std::size_t counted = ex::counted_checks(checks);
  const std::size_t passed = counted - ex::failed_checks(checks);
  for (const ex::ReproductionCheck& c : checks) {
    const char* result = c.measurement ? "MEAS" : c.pass ? "PASS" : "**FAIL**";
    r << "| " << result << " | " << c.design << " | " << c.scenario << " | " << c.what
      << (c.measurement ? " (" + c.reason + ")" : std::string()) << " | "
      << (c.measured_text.empty() ? fmt("%.4f", c.measured) : c.measured_text) << " | "
      << (c.upper ? "<= " : ">= ") << fmt("%.4f", c.bound) << " |\n";
  }
  r << "\n" << passed << " of " << counted << " checks pass.\n\n";

  r << "## Observer\n\nAbrupt fault (onset faster than the observer's beta): convergence is the "
       "time after the "
       "onset from which the 0.25 s mean estimation error stays within 5 % of the fault up to the "
       "next event "
       "(the removal or a compensation switch), held for at least 2 s and for at least as long as "
       "it "
       "took to converge; error: RMS of "
       "f_loss - f̂_loss after convergence over the fault's size. Gradual fault: convergence is not "
       "defined "
       "(the estimate tracks the fault from the start); error: RMS over the whole fault window.\n\n"
       "| scenario | onset | convergence, default noise | error, default noise | convergence, "
       "noise off | error, noise off |\n"
       "| --- | --- | ---: | ---: | ---: | ---: |\n";
  for (std::size_t d = 0; d < 2; ++d) {  // the paper's design, then the adaptive one
    for (std::size_t i = 0; i < n; ++i) {
      const ex::ObserverMetrics& a = results[2 * d * n + i].summary.observer;
      const ex::ObserverMetrics& b = results[(2 * d + 1) * n + i].summary.observer;
      r << "| " << rows[i].scenario << (d == 1 ? " (adaptive)" : "") << " | "
        << (a.has_abrupt() ? "abrupt" : "gradual") << " | " << conv_text(a) << " | "
        << error_text(a) << " | " << conv_text(b) << " | " << error_text(b) << " |\n";
    }
  }
  r << "\n## Figures\n\n";
  if (figures == nullptr) {
    r << "Not drawn (`--no-figures`). Run `supertwist paper` without it, or `supertwist plot "
      << out << "`.\n\n";
  } else if (!figures->ok) {
    r << "Figures were skipped: " << figures->message
      << ". Install Debian's python3-matplotlib and run "
      << "`supertwist plot " << out << "`.\n\n";
  } else {
    auto image = [&](const std::string& file, const std::string& alt) {
      std::error_code ec;
      if (fs::exists(fs::path(out) / "figures" / file, ec))
        r << "![" << alt << "](figures/" << file << ")\n\n";
    };
    image("paper_ez.png", "Altitude error e_z of the four flights, like Fig. 2 (a)-(d)");
    for (const ex::Table1Row& row : rows) {
      r << "### " << row.label << "\n\n";
      image(row.scenario + "_fig2.png",
            row.label + ": tracking errors and estimated thrust loss (Fig. 2 layout)");
      image(row.scenario + "_path.png", row.label + ": flown path over the desired one");
    }
  }

  r << "## Parameters\n\nShared by the flights (the paper's values; the vehicle is **assumed**, "
       "docs/design.md):\n\n";
  const ex::Scenario& s0 = flights.front();
  const auto& c = s0.config;
  r << "| parameter | value |\n| --- | --- |\n"
    << "| observer alpha, beta (8) | " << fmt("%.4g", c.controller.observer.alpha) << " N^1/2/s, "
    << fmt("%.4g", c.controller.observer.beta) << " N/s |\n"
    << "| controller lambda (10), lambda_omega (14) | " << vec3(c.controller.controller.lambda)
    << " 1/s, " << fmt("%.4g", c.controller.controller.lambda_omega) << " 1/s |\n"
    << "| super-twisting k1, k2 (11) | " << vec3(c.controller.controller.k1) << ", "
    << vec3(c.controller.controller.k2) << " |\n"
    << "| model mass, C_L, C_D | " << fmt("%.4g", c.controller.model.mass_kg) << " kg, "
    << fmt("%.4g", c.controller.model.aero.c_lift) << ", "
    << fmt("%.4g", c.controller.model.aero.c_drag) << " N s^2/m^2 |\n"
    << "| plant mass, max thrust per motor | " << fmt("%.4g", c.sim.vehicle.mass_kg) << " kg, "
    << fmt("%.4g", c.sim.vehicle.max_thrust_per_motor_N) << " N |\n"
    << "| rates: physics, inner loop, controller, mocap | " << c.sim.rates.physics_hz << ", "
    << c.sim.rates.inner_loop_hz << ", " << c.sim.rates.controller_hz << ", "
    << c.sim.rates.mocap_hz << " Hz |\n"
    << "| mocap noise: position, velocity; latency | "
    << fmt("%.4g", c.sim.sensors.mocap.position_sigma_m) << " m, "
    << fmt("%.4g", c.sim.sensors.mocap.velocity_sigma_mps) << " m/s; "
    << fmt("%.4g", c.sim.sensors.mocap.latency_s) << " s |\n"
    << "| duration, seed | " << fmt("%.4g", c.duration_s) << " s, " << c.seed << " |\n\n";
  r << "Per flight:\n\n| scenario | fault | magnitude | window [s] | ramp [s] | compensation [s] | "
       "resolved scenario |\n"
       "| --- | --- | ---: | --- | ---: | --- | --- |\n";
  for (std::size_t i = 0; i < n; ++i) {
    const ex::Scenario& s = flights[i];
    const auto& f = s.config.fault;
    const auto& w = s.config.compensation;
    const bool additive = f.type == fault::FaultType::kAdditive;
    r << "| " << s.name << " | "
      << (s.fault_shape == ex::FaultShape::kGradual ? "gradual " : "abrupt ")
      << fault_type_name(f.type) << " | " << fmt("%.4g", f.profile.magnitude)
      << (additive ? " m/s^2" : "") << " | " << fmt("%g", f.profile.t_start_s) << "-"
      << fmt("%g", f.profile.t_end_s) << " | " << fmt("%.4g", f.profile.ramp_s) << " | on "
      << fmt("%g", w.t_on_s) << ", off "
      << (std::isinf(w.t_off_s) ? std::string("never") : fmt("%g", w.t_off_s)) << " | [" << s.name
      << "/scenario.yaml](" << s.name << "/scenario.yaml) |\n";
  }
  return r.str();
}

}  // namespace

void register_paper(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PaperOptions>();
  CLI::App* cmd = app.add_subcommand(
      "paper",
      "Reproduce the paper's four flights (abrupt/gradual x additive/effectiveness thrust loss) "
      "and\n"
      "its Table I in simulation, with the shipped scenarios (scenarios/paper/, embedded). Writes\n"
      "DIR/table1.md, DIR/table1.csv and DIR/<scenario>/{log.csv,summary.json,scenario.yaml}; "
      "also\n"
      "flies each scenario with sensor noise off for the observer-accuracy check.");
  cmd->add_option("--out,-o", o->out, "Output directory")->capture_default_str();
  cmd->add_option("--jobs,-j", o->jobs, "Parallel flights (0: all cores)")
      ->check(CLI::Range(0u, 1024u));
  add_setpoint_option(cmd, o->setpoint);
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->add_flag("--no-timing", o->no_timing, "Leave wall-clock figures out of the summaries");
  cmd->add_flag(
      "--no-figures", o->no_figures,
      "Do not draw DIR/figures/*.png (they need python3-matplotlib; `supertwist plot DIR`\n"
      "draws them later). DIR/report.md is written either way");
  cmd->callback([o, &exit_code]() {
    const std::vector<ex::Table1Row>& rows = ex::paper_table1();
    std::vector<ex::Scenario> flights;
    flights.reserve(4 * rows.size() + 1);  // the four sets of flights below, and the nominal one
    for (const ex::Table1Row& row : rows) {
      flights.push_back(ex::parse_scenario(ex::embedded_scenario_text(row.scenario),
                                           "scenarios/paper/" + row.scenario + ".yaml"));
    }
    // [0, n) as shipped, [n, 2n) noise off, [2n, 3n) adaptive observer, [3n, 4n) adaptive with
    // noise off, 4n the fault-free nominal flight (what RMS e_z is without any fault).
    const std::size_t n = flights.size();
    for (std::size_t i = 0; i < n; ++i) flights.push_back(ex::noiseless_variant(flights[i]));
    for (std::size_t i = 0; i < n; ++i) flights.push_back(ex::adaptive_variant(flights[i]));
    for (std::size_t i = 0; i < n; ++i)
      flights.push_back(ex::adaptive_variant(flights[n + i]));  // NAME_noiseless_adaptive
    flights.push_back(
        ex::parse_scenario(ex::embedded_scenario_text("nominal"), "scenarios/paper/nominal.yaml"));
    for (ex::Scenario& f : flights) apply_setpoint(o->setpoint, f);
    const ex::OutputLock lock = ex::OutputLock::exclusive(o->out);
    if (!o->quiet)
      std::fprintf(stderr,
                   "flying %zu paper scenarios (+ %zu noiseless), the same with the adaptive "
                   "observer, and the nominal flight, on %u threads\n",
                   n, n, o->jobs ? o->jobs : ex::default_jobs());
    const auto progress = [&](std::size_t i, std::size_t done, std::size_t total) {
      if (!o->quiet) std::fprintf(stderr, "  [%zu/%zu] %s\n", done, total, flights[i].name.c_str());
    };
    const std::vector<ex::RunResult> results = ex::run_scenarios(flights, o->jobs, progress);
    std::vector<ex::Table1Measured> measured, measured_adaptive;
    std::vector<ex::ReproductionCheck> checks;
    for (std::size_t i = 0; i < flights.size(); ++i) {
      ex::write_run_results(o->out + "/" + flights[i].name, flights[i], results[i].log,
                            results[i].summary, !o->no_timing);
    }
    for (std::size_t i = 0; i < n; ++i) {
      measured.push_back({&rows[i], &results[i].summary});
      const std::vector<ex::ReproductionCheck> c =
          ex::check_reproduction(rows[i], results[i].summary, results[n + i].summary);
      checks.insert(checks.end(), c.begin(), c.end());
    }
    for (std::size_t i = 0; i < n; ++i) {
      measured_adaptive.push_back({&rows[i], &results[2 * n + i].summary});
      const std::vector<ex::ReproductionCheck> c =
          ex::check_adaptive(rows[i], results[2 * n + i].summary, results[3 * n + i].summary,
                             results[i].summary, results[4 * n].summary);
      checks.insert(checks.end(), c.begin(), c.end());
    }
    const std::string md = ex::table1_markdown(measured);
    const std::string md_adaptive = ex::adaptive_table_markdown(measured_adaptive, measured);
    ex::write_files_atomically(
        o->out, {{"table1.csv", ex::table1_csv(measured)},
                 {"table1.md", md},
                 {"table1_adaptive.csv", ex::adaptive_table_csv(measured_adaptive, measured)},
                 {"table1_adaptive.md", md_adaptive}});
    // Figures, then the report that links them. Missing Python/matplotlib is not an error here:
    // the tables are written; the report and the console say the figures were skipped.
    PlotOutcome figures;
    if (!o->no_figures) {
      // The plot script lists the files it wrote (under "figures:"); it prints nothing if it fails.
      figures = draw_figures(o->out, "", o->quiet, o->quiet ? "" : "\nfigures:");
      if (!figures.ok)
        std::fprintf(stderr, "supertwist: figures skipped: %s\n", figures.message.c_str());
    }
    ex::write_files_atomically(
        o->out, {{"report.md", paper_report(o->out, rows, flights, results, md, md_adaptive, checks,
                                            o->no_figures ? nullptr : &figures)}});
    if (!o->quiet)
      std::printf("\nreport in %s/report.md\nresults in %s/\n", o->out.c_str(), o->out.c_str());
    // The checks, then Table I last, so that `make run` ends with the table.
    if (!o->quiet) {
      std::printf(
          "\nObserver: an abrupt fault's convergence after onset (the 0.25 s mean error within 5 "
          "%% of the fault\n"
          "up to the next event, for at least 2 s and as long as it took) and RMS estimation error "
          "after it; a gradual "
          "fault's RMS\n"
          "error over the whole window (errors over the fault's size):\n");
      for (std::size_t d = 0; d < 2; ++d) {  // the paper's design, then the adaptive one
        for (std::size_t i = 0; i < n; ++i) {
          const ex::ObserverMetrics& a = results[2 * d * n + i].summary.observer;
          const ex::ObserverMetrics& b = results[(2 * d + 1) * n + i].summary.observer;
          std::printf(
              "  %s (%s onset, %s observer)\n    default noise: convergence: %s; error: %s\n"
              "    noise off:     convergence: %s; error: %s\n",
              rows[i].scenario.c_str(), a.has_abrupt() ? "abrupt" : "gradual",
              d == 0 ? "paper's" : "adaptive", conv_text(a).c_str(), error_text(a).c_str(),
              conv_text(b).c_str(), error_text(b).c_str());
        }
      }
      std::printf("\nReproduction checks (the paper's claims, measured):\n%s",
                  ex::format_checks(checks).c_str());
      const std::size_t failed = ex::failed_checks(checks);
      if (failed > 0) {
        std::printf(
            "%zu of %zu checks not met; why, with the evidence: README.md, sections "
            "\"Reproducing the paper\" and \"The adaptive observer\".\n",
            failed, ex::counted_checks(checks));
      }
      std::printf("\n%s\n%s", md.c_str(), md_adaptive.c_str());
    }
    std::size_t crashed = 0;
    for (std::size_t i = 0; i < flights.size(); ++i) {
      if (!results[i].summary.crash) continue;
      ++crashed;
      std::fprintf(stderr, "supertwist paper: %s CRASHED at %.2f s: %s\n", flights[i].name.c_str(),
                   results[i].summary.crash->time_s, crash_text(*results[i].summary.crash).c_str());
    }
    exit_code = crashed > 0 ? kExitCrashed : kExitOk;
  });
}

}  // namespace supertwist::cli
