// What the reproduction of the paper must show, as checks shared by `supertwist paper`
// (which prints them) and the integration test (which asserts them):
//   * 15-30 s (fault on, compensation on): RMS e_z <= the paper's Table I value;
//   * 30-45 s (fault on, compensation off): RMS e_z >= 3x the 15-30 s value;
//   * 0-15 s: RMS e_z < 0.02 m;
//   * observer: convergence within 1.5 s of an abrupt fault; RMS estimation error after
//     convergence <= 20 % of the fault's size with the default sensor noise and <= 2 % with all
//     sensor noise off.
#pragma once

#include <string>
#include <vector>

#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/summary.hpp"
#include "supertwist/experiment/table1.hpp"

namespace supertwist::experiment {

struct ReproductionCheck {
  std::string scenario;
  std::string what;      ///< e.g. "RMS e_z 15-30 s <= paper"
  double measured = 0.0;
  double bound = 0.0;
  bool upper = true;     ///< measured <= bound (else measured >= bound)
  bool pass = false;
};

/// The same scenario with every sensor noise switched off (latency kept): for the 2 % check.
Scenario noiseless_variant(const Scenario& s);

/// Checks for one Table I row: `noisy` from the scenario as shipped, `noiseless` from its
/// noiseless_variant(). `abrupt` enables the convergence-time check.
std::vector<ReproductionCheck> check_reproduction(const Table1Row& row, bool abrupt, const Summary& noisy,
                                                  const Summary& noiseless);

/// One line per check: "PASS abrupt_additive: RMS e_z 15-30 s <= paper: 0.021 <= 0.032".
std::string format_checks(const std::vector<ReproductionCheck>& checks);

}  // namespace supertwist::experiment
