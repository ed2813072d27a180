#include "supertwist/experiment/table1.hpp"

#include <cstdio>

#include "supertwist/record/number_format.hpp"

namespace supertwist::experiment {

using record::format_number;

const std::vector<Table1Row>& paper_table1() {
  static const std::vector<Table1Row> rows = {
      {"abrupt_additive", "Abrupt additive", {0.019, 0.032, 0.260, 0.306}},
      {"gradual_additive", "Gradual additive", {0.014, 0.007, 0.220, 0.113}},
      {"abrupt_effectiveness", "Abrupt effectiveness", {0.014, 0.066, 0.278, 0.349}},
      {"gradual_effectiveness", "Gradual effectiveness", {0.008, 0.010, 0.193, 0.105}},
  };
  return rows;
}

namespace {
std::string cell(double measured, double paper) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f (%.3f)", measured, paper);
  return buf;
}
}  // namespace

std::string table1_markdown(const std::vector<Table1Measured>& rows) {
  std::string out =
      "RMS altitude error e_z [m] per phase: measured in simulation (paper's Table I)\n\n"
      "| Loss type | 0-15 s | 15-30 s | 30-45 s | 45-60 s |\n"
      "| --- | --- | --- | --- | --- |\n"
      "| | comp. on, fault off | comp. on, fault on | comp. off, fault on | comp. off, fault off "
      "|\n";
  for (const Table1Measured& m : rows) {
    out += "| " + m.row->label;
    for (std::size_t p = 0; p < 4; ++p) {
      const double v = p < m.summary->phases.size() ? m.summary->phases[p].rms_ez : 0.0;
      out += " | " + cell(v, m.row->paper[p]);
    }
    out += " |\n";
  }
  return out;
}

std::string table1_csv(const std::vector<Table1Measured>& rows) {
  std::string out = "scenario,phase_t0,phase_t1,measured_rms_ez,paper_rms_ez\n";
  for (const Table1Measured& m : rows) {
    for (std::size_t p = 0; p < 4 && p < m.summary->phases.size(); ++p) {
      const PhaseMetrics& ph = m.summary->phases[p];
      out += m.row->scenario + "," + format_number(ph.t0) + "," + format_number(ph.t1) + "," +
             format_number(ph.rms_ez) + "," + format_number(m.row->paper[p]) + "\n";
    }
  }
  return out;
}

namespace {
double phase_rms(const Table1Measured& m, std::size_t p) {
  return p < m.summary->phases.size() ? m.summary->phases[p].rms_ez : 0.0;
}
}  // namespace

std::string adaptive_table_markdown(const std::vector<Table1Measured>& adaptive,
                                    const std::vector<Table1Measured>& paper_design) {
  std::string out =
      "RMS altitude error e_z [m] per phase with the adaptive observer (the paper's design)\n\n"
      "| Loss type | 0-15 s | 15-30 s | 30-45 s | 45-60 s |\n"
      "| --- | --- | --- | --- | --- |\n"
      "| | comp. on, fault off | comp. on, fault on | comp. off, fault on | comp. off, fault off "
      "|\n";
  for (std::size_t i = 0; i < adaptive.size() && i < paper_design.size(); ++i) {
    out += "| " + adaptive[i].row->label;
    for (std::size_t p = 0; p < 4; ++p)
      out += " | " + cell(phase_rms(adaptive[i], p), phase_rms(paper_design[i], p));
    out += " |\n";
  }
  return out;
}

std::string adaptive_table_csv(const std::vector<Table1Measured>& adaptive,
                               const std::vector<Table1Measured>& paper_design) {
  std::string out = "scenario,phase_t0,phase_t1,adaptive_rms_ez,paper_design_rms_ez\n";
  for (std::size_t i = 0; i < adaptive.size() && i < paper_design.size(); ++i) {
    const Summary& a = *adaptive[i].summary;
    for (std::size_t p = 0; p < 4 && p < a.phases.size(); ++p) {
      out += adaptive[i].row->scenario + "," + format_number(a.phases[p].t0) + "," +
             format_number(a.phases[p].t1) + "," + format_number(a.phases[p].rms_ez) + "," +
             format_number(phase_rms(paper_design[i], p)) + "\n";
    }
  }
  return out;
}

}  // namespace supertwist::experiment
