#include "supertwist/record/log_csv.hpp"

#include "supertwist/record/number_format.hpp"

namespace supertwist::record {

void append_log_csv_header(std::string& out) {
  for (std::size_t i = 0; i < LogRow::kColumnCount; ++i) {
    if (i) out += ',';
    out += LogRow::kColumns[i];
  }
}

void append_log_csv_row(std::string& out, const LogRow& row) {
  for (std::size_t i = 0; i < LogRow::kColumnCount; ++i) {
    if (i) out += ',';
    append_number(out, row.value(i));
  }
}

std::string log_csv(const FlightLog& log) {
  std::string out;
  out.reserve(64 + log.rows.size() * LogRow::kColumnCount * 12);
  append_log_csv_header(out);
  out += '\n';
  for (const LogRow& r : log.rows) {
    append_log_csv_row(out, r);
    out += '\n';
  }
  return out;
}

}  // namespace supertwist::record
