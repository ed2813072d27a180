// Monte Carlo campaigns: a base scenario plus distributions over any scenario field,
// and a number of runs. Run i is a pure function of (campaign, i): its sample comes from a
// generator seeded by the campaign seed and i alone, so it is the same however many threads,
// shards or MPI ranks run the campaign, and in whatever order, and however many runs it has.
//
// Campaign file (YAML):
//   name: mass_and_lift               # optional
//   base: ../scenarios/paper/abrupt_additive.yaml   # a scenario file, or
//   # scenario: {fault: {type: additive}}           # an inline scenario mapping
//   overrides: {duration: 30}         # optional: merged into the base key by key (mappings merge,
//                                     #   anything else replaces), before the parameters
//   runs: 1000                        # number of runs (with grids: any number;
//                                     #   run i uses grid cell i mod cells)
//   seed: 1                           # campaign seed
//   parameters:                       # dotted scenario paths; list elements as key[i]
//     vehicle.mass: {uniform: [0.72, 0.88]}
//     model.c_lift: {normal: [1.2, 0.12]}
//     fault.type: {choice: [additive, effectiveness]}
//     fault.magnitude: {grid: [0.5, 1.0, 1.5]}
//     sensors.latency: {uniform: [0.0, 0.03]}
//     trajectory: {grid: [{type: hover}, {type: lemniscate, a: 1.5}]}   # a section: its values
//                                     #   are mappings, each replacing the whole section (keys
//                                     #   left out take their defaults, not the base's)
// `base:` is resolved relative to the campaign file's folder, not the working directory (an
// absolute path is used as it is).
// Unless `seed` is a parameter, each run's scenario seed is derived from (campaign seed, i).
//
// Identity: a results directory records the campaign (DIR/campaign.txt: name, seed, parameters
// and the resolved base scenario, everything that decides what run i is) and refuses any other.
// `runs` is not part of it: raising it flies only the new runs; lowering it writes runs.csv and
// the aggregate over the first `runs` runs and leaves the other per-run files where they are.
// Numbers are plain YAML scalars: a quoted one ("20") is a string, an error where a number is read.
// `runs` (1 to 100000000) and `seed` (0 to 2^64 - 1) are integers, written as such (not 1e3);
// a `seed` parameter takes choice or grid integers. A parameter path is given once; a choice or
// grid lists at most 1000 values, all of them at most 10000, and the grid's cells (the product
// of its sizes) are at most 100000000. The file is read as input_file.hpp says (a regular file
// of at most 1 MiB of UTF-8, strict YAML), and so is its `base:`.
//
// Parameters apply in the order given, so a field after its section overrides the replaced one.
// A campaign with a grid also gets a per-cell table (CampaignAggregate::cells_csv()): cells.csv,
// and the same table at the end of aggregate.md.
// runs.csv: a metric without a value is an empty cell (a phase not flown after a crash, an observer
// that did not converge, a gradual fault's convergence time: summary.hpp's nulls); the aggregate
// leaves such runs out of the statistics and counts them as failures, except a gradual fault's
// missing convergence time, which is not one. A run counts once: crashed, or diverged without
// crashing (max |e| > 2 m).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/summary.hpp"

namespace supertwist::experiment {

struct CampaignCounts;

struct Distribution {
  enum class Kind { kUniform, kNormal, kChoice, kGrid };
  std::string path;  ///< e.g. "vehicle.mass", "vehicle.inertia[2]"
  Kind kind = Kind::kUniform;
  double a = 0.0, b = 0.0;          ///< uniform [a, b]; normal (mean a, sigma b)
  std::vector<std::string> values;  ///< choice / grid values, as YAML scalars (flow mappings)
  /// The path names a section (a mapping): each value is a mapping that replaces it.
  bool mapping = false;
};

struct Campaign {
  std::string name = "campaign";
  std::string source;     ///< file name, for messages
  std::string base_yaml;  ///< the base scenario, fully resolved
  /// The same with every optional section written out (wind, battery, ground, the lift law, the
  /// hover calibration), so that a parameter may name their fields: the tree the parameters are
  /// checked against and applied to (base_yaml stays the campaign's identity).
  std::string full_yaml;
  std::vector<Distribution> parameters;
  std::size_t runs = 1;
  std::uint64_t seed = 1;
  std::vector<std::string> metric_columns;  ///< runs.csv metric columns (from the base's phases)
  [[nodiscard]] std::size_t grid_cells() const;  ///< product of the grid sizes (1 without grids)
  /// A canonical text of the campaign without its run count: equal texts mean that run i is the
  /// same in both, whatever their `runs` (for resuming and growing).
  [[nodiscard]] std::string canonical() const;
};

/// Loads and validates a campaign (ScenarioError naming file, line and key on bad input). Every
/// parameter path, grid cell and choice value is checked by building its scenario; a drawn
/// (uniform, normal) value out of a field's range fails only that run (valid = false, reported).
Campaign load_campaign(const std::string& path);
/// base_dir: the campaign file's folder, which a relative `base:` is resolved against.
Campaign parse_campaign(const std::string& yaml_text, const std::string& source,
                        const std::string& base_dir);

struct RunSample {
  std::size_t index = 0;
  std::vector<std::string> values;  ///< one per parameter, as written into the scenario
  std::uint64_t seed = 0;           ///< the run's scenario seed
};

/// The sample of run i (deterministic in campaign and i).
RunSample sample_run(const Campaign& c, std::size_t i);
/// The scenario of a sample (throws ScenarioError if the sample makes an invalid scenario).
Scenario scenario_for(const Campaign& c, const RunSample& s);
/// The same scenario as YAML text (the base with the sample's values written in): parsed, it is
/// scenario_for's scenario, whose error messages quote its lines.
std::string sample_yaml(const Campaign& c, const RunSample& s);

/// Per-run metrics, as one CSV row of runs.csv.
struct RunRow {
  RunSample sample;
  bool valid = true;  ///< false: the sample gave an invalid scenario (error kept)
  std::string error;
  bool crashed = false;
  bool diverged = false;   ///< crashed, or max |e| above 2 m
  double max_abs_e = 0.0;  ///< max |x - x_d| over the flight [m]
  std::vector<PhaseMetrics> phases;
  std::optional<double>
      convergence_time;                   ///< summary.hpp's observer.convergence_time (empty: null)
  std::optional<double> rms_error_ratio;  ///< observer.rms_error_ratio (empty: null)
  /// fault_response's max |e_z| in the 5 s after the onset / the removal, the worst over the fault
  /// windows (empty: no fault, or a window without a value) [m].
  std::optional<double> max_abs_ez_after_onset, max_abs_ez_after_removal;
  /// observer.converged: every abrupt window converged (empty: no abrupt window, or no observer).
  std::optional<bool> converged;
  bool landed = false;    ///< The flight ended on a landing (summary status landed)
  double flight_s = 0.0;  ///< Mission time flown [s] (to the end, the crash or the landing)
  /// The fault alarm (summary.json alarm): detection delay [s] (empty: no fault, not detected, or
  /// no alarm), false alarms (-1: no alarm); the failsafe's trigger time [s] (empty: none).
  std::optional<double> detection_delay;
  double false_alarms = -1.0;
  std::optional<double> failsafe_time;
  /// The vertical speed of the touchdown that ended the flight (a landing, or the hard touchdown of
  /// a crash) [m/s]; empty when it did not end on the ground.
  std::optional<double> touchdown_speed;
  /// Diverged without crashing: max |e| above 2 m, the vehicle still flying.
  [[nodiscard]] bool diverged_only() const noexcept { return diverged && !crashed; }
};

/// Flies run i: sample, scenario, flight, metrics. Never throws for a bad sample (valid = false).
RunRow run_campaign_run(const Campaign& c, std::size_t i);

/// runs.csv header for this campaign (column names), and one row.
std::string runs_csv_header(const Campaign& c);
std::string runs_csv_row(const Campaign& c, const RunRow& r);
/// Parses a row written by runs_csv_row back (for resuming and gathering); false if malformed.
bool parse_runs_csv_row(const Campaign& c, const std::string& line, RunRow& out);

// ---- running a campaign (threads here; shards and MPI ranks choose disjoint index sets) ----

/// The run indices this process owns: i in [0, runs) with i % shard_n == shard_k and
/// (i / shard_n) % ranks == rank (so shards and ranks compose).
std::vector<std::size_t> campaign_indices(const Campaign& c, std::size_t shard_k,
                                          std::size_t shard_n, std::size_t rank = 0,
                                          std::size_t ranks = 1);
/// The runs a process owns, the set campaign_indices() lists, without listing it.
struct RunSelection {
  std::size_t shard_k = 0, shard_n = 1, rank = 0, ranks = 1;
  [[nodiscard]] bool owns(std::size_t i) const noexcept {
    return i % shard_n == shard_k && (i / shard_n) % ranks == rank;
  }
  /// The first run i >= from, i < runs, that this selection owns; `runs` when there is none. So
  /// `for (i = next(0, runs); i < runs; i = next(i + 1, runs))` visits the set in order.
  [[nodiscard]] std::size_t next(std::size_t from, std::size_t runs) const noexcept;
};
/// Creates DIR and DIR/runs/, and records the campaign in DIR/campaign.txt; a DIR that already
/// holds a different campaign (any difference but `runs`) is a ScenarioError naming the first
/// difference (resuming must not mix campaigns).
void prepare_campaign_dir(const std::string& dir, const Campaign& c);
/// Indices of the finished runs in DIR/runs/ at or beyond c.runs (kept from when the campaign had
/// more runs; runs.csv leaves them out), sorted.
std::vector<std::size_t> runs_beyond(const std::string& dir, const Campaign& c);
/// Completed runs found in DIR/runs/ (one file per run, written atomically) with index < c.runs.
std::vector<RunRow> read_completed_runs(const std::string& dir, const Campaign& c);
/// Which of runs 0 .. c.runs-1 are complete in DIR/runs/: one pass over the folder, one bit per
/// run (a campaign of 10^8 runs: 12.5 MB).
std::vector<bool> completed_run_set(const std::string& dir, const Campaign& c);
/// Writes one run's row to DIR/runs/<index>.csv atomically.
void write_completed_run(const std::string& dir, const Campaign& c, const RunRow& r);
/// Flies the given runs on `jobs` threads, writing each to DIR/runs/ as it completes (so a killed
/// campaign resumes where it stopped); progress(done, total) after each. Each thread flies up to
/// `lockstep` runs at a time in lock-step (LockstepFlights, runner.hpp; 1: one after the other):
/// the rows are the same whatever jobs and lockstep are.
std::vector<RunRow> run_campaign(const std::string& dir, const Campaign& c,
                                 const std::vector<std::size_t>& indices, unsigned jobs,
                                 const std::function<void(std::size_t, std::size_t)>& progress = {},
                                 std::size_t lockstep = LockstepFlights::kDefaultWidth);
/// Flies the runs of `sel` that are not `done` (completed_run_set()), in increasing index order,
/// on `jobs` threads (lock-step as above), writing each to DIR/runs/ as it completes; on_row(row)
/// after each (serialised; may be empty). Memory does not depend on the number of runs; each run
/// costs the same whatever the number already in DIR/runs/. Returns the number flown.
std::size_t run_campaign(const std::string& dir, const Campaign& c, const RunSelection& sel,
                         const std::vector<bool>& done, unsigned jobs,
                         const std::function<void(const RunRow&)>& on_row = {},
                         std::size_t lockstep = LockstepFlights::kDefaultWidth);
/// When runs 0 .. c.runs-1 are all in DIR/runs/, writes DIR/runs.csv (those runs, in order:
/// streamed, one run file read at a time), and DIR/aggregate.csv / aggregate.md over them;
/// returns the number of runs still missing (0: written), and how the runs ended in *counts.
/// Memory: 8 bytes per run and metric for the percentiles (10^5 runs of 14 metrics: 11 MB).
std::size_t finalize_campaign(const std::string& dir, const Campaign& c,
                              CampaignCounts* counts = nullptr);

/// How the runs ended: each run is counted once (a crashed run is not also counted as diverged).
struct CampaignCounts {
  std::size_t crashed = 0;        ///< The simulated vehicle crashed.
  std::size_t diverged_only = 0;  ///< Did not crash, but max |e| went above 2 m.
  std::size_t invalid = 0;        ///< The sample gave an invalid scenario.
  std::size_t landed = 0;         ///< Ended on a landing (e.g. after the failsafe).
  std::size_t failsafes = 0;      ///< The thrust-margin failsafe triggered.
  std::size_t false_alarms = 0;   ///< Of the fault alarm, over every valid run.
  double flight_s = 0.0;          ///< Mission time flown by the valid runs [s].
  void add(const RunRow& r) noexcept;
};
CampaignCounts count_outcomes(const std::vector<RunRow>& rows);

/// The aggregate over runs fed one by one (in index order): per metric mean, p50, p95, max,
/// count, failures. Keeps the metric values only (8 bytes per run and metric).
class CampaignAggregate {
 public:
  explicit CampaignAggregate(const Campaign& c);
  void add(const RunRow& r);
  [[nodiscard]] std::string csv() const;
  [[nodiscard]] std::string markdown() const;
  /// The per-cell table (cells.csv): one row per grid cell (run i is cell i mod grid_cells()),
  /// the grid parameters' values, then runs, failed (invalid, crashed or diverged), abrupt (runs
  /// with an abrupt fault window and an observer), converged (of those, the runs whose every
  /// abrupt window converged), and the median (p50) and worst (max) over the cell's runs that
  /// neither failed nor lack the value of observer_rms_error_ratio, max_abs_ez_after_onset and
  /// max_abs_ez_after_removal. Empty when the campaign has no grid, or more than kMaxTableCells
  /// cells (markdown() then leaves the table out too).
  [[nodiscard]] std::string cells_csv() const;
  static constexpr std::size_t kMaxTableCells = 10000;
  [[nodiscard]] const CampaignCounts& counts() const noexcept { return counts_; }

 private:
  struct Stat {
    double mean = 0, p50 = 0, p95 = 0, max = 0;
    std::size_t count = 0, failures = 0;
  };
  [[nodiscard]] std::vector<std::pair<std::string, Stat>> stats() const;
  struct Cell {
    std::size_t runs = 0, failed = 0, abrupt = 0, converged = 0;
    std::vector<double> ratio, onset, removal;  ///< The runs with a value
  };
  /// Cell columns of one cell: p50 and max of each of the three, "" when there is no value.
  [[nodiscard]] std::vector<std::string> cell_stats(const Cell& k, bool markdown) const;
  const Campaign* c_;
  std::vector<Cell> cells_;                  ///< One per grid cell (none without a grid)
  std::vector<std::vector<double>> values_;  ///< Per metric, the runs that count
  std::vector<std::size_t> failures_;        ///< Per metric
  CampaignCounts counts_;
  std::size_t runs_ = 0;
};

/// Aggregate table over rows (sorted by index): CampaignAggregate fed the rows.
std::string aggregate_csv(const Campaign& c, const std::vector<RunRow>& rows);
std::string aggregate_markdown(const Campaign& c, const std::vector<RunRow>& rows);

}  // namespace supertwist::experiment
