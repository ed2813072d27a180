// Table I of the paper (experimental RMS of the altitude error [m] per phase) beside the same
// figures measured in simulation, as markdown, CSV and console text.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "supertwist/experiment/summary.hpp"

namespace supertwist::experiment {

struct Table1Row {
  std::string scenario;           ///< e.g. "abrupt_additive"
  std::string label;              ///< e.g. "Abrupt additive"
  std::array<double, 4> paper{};  ///< Paper's RMS e_z [m], phases 0-15, 15-30, 30-45, 45-60 s
};

/// The paper's Table I, in its row order.
const std::vector<Table1Row>& paper_table1();

/// One measured row: the summary of the flight of that scenario.
struct Table1Measured {
  const Table1Row* row;
  const Summary* summary;
};

/// Markdown table: each cell "measured (paper)", in metres with 3 decimals.
std::string table1_markdown(const std::vector<Table1Measured>& rows);
/// CSV: scenario, phase_t0, phase_t1, measured_rms_ez, paper_rms_ez (full precision).
std::string table1_csv(const std::vector<Table1Measured>& rows);

/// The same four flights with the adaptive observer beside the paper design's (same order):
/// markdown, each cell "adaptive (paper design)" [m], 3 decimals.
std::string adaptive_table_markdown(const std::vector<Table1Measured>& adaptive,
                                    const std::vector<Table1Measured>& paper_design);
/// CSV: scenario, phase_t0, phase_t1, adaptive_rms_ez, paper_design_rms_ez.
std::string adaptive_table_csv(const std::vector<Table1Measured>& adaptive,
                               const std::vector<Table1Measured>& paper_design);

}  // namespace supertwist::experiment
