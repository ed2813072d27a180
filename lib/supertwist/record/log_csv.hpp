// The text of log.csv, shared by `run` (experiment/results_writer.hpp, the whole file at the end)
// and `fly` (the bridge's flight recorder, appended as it flies, with columns of its own after
// these): a header with docs/design.md's columns (LogRow::kColumns, in order), then one line per
// logged controller step, every number in shortest round-trip form (number_format.hpp).
#pragma once

#include <string>

#include "supertwist/record/flight_log.hpp"

namespace supertwist::record {

/// Appends the column names, comma-separated, without a line end.
void append_log_csv_header(std::string& out);

/// Appends the values of one row, comma-separated, without a line end.
void append_log_csv_row(std::string& out, const LogRow& row);

/// The whole file: the header line, then one line per row.
std::string log_csv(const FlightLog& log);

}  // namespace supertwist::record
