#include "supertwist/experiment/campaign.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "supertwist/experiment/runner.hpp"

namespace supertwist::experiment {
namespace {

const char* kCampaign = R"(
name: t
scenario: {duration: 2, fault: {type: additive, start: 0.5, end: 1.5}}
runs: 12
seed: 5
parameters:
  vehicle.mass: {uniform: [0.7, 0.9]}
  model.c_lift: {normal: [1.2, 0.1]}
  fault.type: {choice: [additive, effectiveness]}
  sensors.latency: {grid: [0.0, 0.02]}
  vehicle.inertia[2]: {grid: [0.004, 0.005, 0.006]}
)";

std::string error_of(const std::string& yaml) {
  try {
    parse_campaign(yaml, "c.yaml", ".");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// A run's scenario is read from a copy of the base's tree with the sample written in; through
// the text (sample_yaml, the path an invalid sample's message takes) it is the same scenario,
// field for field, for every shipped campaign and the test campaign above.
TEST(Campaign, ARunsScenarioFromTheTreeIsTheOneFromItsText) {
  std::vector<Campaign> campaigns{parse_campaign(kCampaign, "c.yaml", ".")};
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(SUPERTWIST_SOURCE_DIR) + "/campaigns")) {
    if (e.path().extension() == ".yaml") campaigns.push_back(load_campaign(e.path().string()));
  }
  ASSERT_GE(campaigns.size(), 5u);
  for (const Campaign& c : campaigns) {
    const std::size_t runs = std::min<std::size_t>(c.runs, 7);
    for (std::size_t i = 0; i < runs; ++i) {
      const RunSample s = sample_run(c, i);
      const Scenario tree = scenario_for(c, s);
      const Scenario text = parse_scenario(sample_yaml(c, s), "text");
      ASSERT_EQ(emit_scenario(tree, true), emit_scenario(text, true)) << c.source << " run " << i;
      EXPECT_EQ(tree.name, c.name + "_" + std::to_string(i));
    }
  }
}

TEST(Campaign, SamplesArePureFunctionsOfCampaignAndIndex) {
  const Campaign c = parse_campaign(kCampaign, "c.yaml", ".");
  EXPECT_EQ(c.grid_cells(), 6u);
  const RunSample a = sample_run(c, 7);
  for (std::size_t i = 0; i < 12; ++i) sample_run(c, i);  // other draws in between change nothing
  const RunSample b = sample_run(c, 7);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_NE(sample_run(c, 8).values[0], a.values[0]);
  // Grid cells cycle with the run index: run i uses cell i mod 6, latency fastest.
  EXPECT_EQ(sample_run(c, 0).values[3], "0.0");
  EXPECT_EQ(sample_run(c, 1).values[3], "0.02");
  EXPECT_EQ(sample_run(c, 2).values[4], "0.005");
  EXPECT_EQ(sample_run(c, 6).values[3], sample_run(c, 0).values[3]);
  // The sample lands in the scenario, the run gets its own seed.
  const Scenario s = scenario_for(c, sample_run(c, 2));
  EXPECT_DOUBLE_EQ(s.config.sim.vehicle.inertia_kgm2(2, 2), 0.005);
  EXPECT_DOUBLE_EQ(s.config.sim.vehicle.mass_kg, std::stod(sample_run(c, 2).values[0]));
  EXPECT_DOUBLE_EQ(s.config.controller.model.mass_kg,
                   0.8);  // the model keeps the base value: a mismatch
  EXPECT_EQ(s.config.seed, sample_run(c, 2).seed);
  std::set<std::uint64_t> seeds;
  for (std::size_t i = 0; i < 12; ++i) seeds.insert(sample_run(c, i).seed);
  EXPECT_EQ(seeds.size(), 12u);
}

TEST(Campaign, UniformStaysInItsIntervalAndNormalHasItsMoments) {
  const Campaign c = parse_campaign(R"(
runs: 4000
parameters:
  vehicle.mass: {uniform: [0.7, 0.9]}
  model.c_lift: {normal: [1.2, 0.1]}
)",
                                    "c.yaml", ".");
  double sum = 0, sq = 0;
  for (std::size_t i = 0; i < 4000; ++i) {
    const RunSample s = sample_run(c, i);
    const double m = std::stod(s.values[0]);
    EXPECT_GE(m, 0.7);
    EXPECT_LE(m, 0.9);
    const double l = std::stod(s.values[1]);
    sum += l;
    sq += l * l;
  }
  const double mean = sum / 4000, sd = std::sqrt(sq / 4000 - mean * mean);
  EXPECT_NEAR(mean, 1.2, 0.01);
  EXPECT_NEAR(sd, 0.1, 0.01);
}

TEST(Campaign, RowsRoundTripThroughCsv) {
  const Campaign c = parse_campaign(kCampaign, "c.yaml", ".");
  const RunRow r = run_campaign_run(c, 3);
  ASSERT_TRUE(r.valid) << r.error;
  const std::string line = runs_csv_row(c, r);
  RunRow back;
  ASSERT_TRUE(parse_runs_csv_row(c, line, back));
  EXPECT_EQ(runs_csv_row(c, back), line);
  EXPECT_EQ(back.sample.index, 3u);
  EXPECT_FALSE(parse_runs_csv_row(c, "3,4,5\n", back));
}

TEST(Campaign, RejectsBadCampaignsNamingTheProblem) {
  EXPECT_NE(error_of("runz: 3\n").find("runz: unknown key"), std::string::npos);
  EXPECT_NE(error_of("parameters: {vehicle.weight: {uniform: [1, 2]}}\n")
                .find("parameters.vehicle.weight: is not a scenario field"),
            std::string::npos);
  EXPECT_NE(error_of("parameters: {vehicle.mass: {lognormal: [1, 2]}}\n")
                .find("'lognormal' is not one of"),
            std::string::npos);
  EXPECT_NE(
      error_of("parameters: {vehicle.mass: {uniform: [2, 1]}}\n").find("uniform needs lo <= hi"),
      std::string::npos);
  EXPECT_NE(error_of("parameters: {vehicle.inertia: {uniform: [1, 2]}}\n").find("is a list"),
            std::string::npos);
  EXPECT_NE(error_of("parameters: {fault.type: {choice: [additive, sideways]}}\n")
                .find("fault.type: 'sideways' is not one of"),
            std::string::npos);
  EXPECT_NE(
      error_of("runs: 0\n").find("c.yaml:1:7: runs: 0 is out of range (allowed [1, 100000000])"),
      std::string::npos);
  EXPECT_NE(
      error_of("base: /nonexistent.yaml\n").find("c.yaml:1:7: base: '/nonexistent.yaml' not found"),
      std::string::npos);
}

TEST(Campaign, SeedsAndRunCountsAreIntegersThatFit) {
  // A seed read through a double became 0 (1e300, 2^64) or its neighbour (2^53 + 1).
  const std::string base = "scenario: {duration: 1, phases: [[0, 1]]}\n";
  EXPECT_EQ(parse_campaign(base + "seed: 9007199254740993\n", "c.yaml", ".").seed,
            9007199254740993ull);
  EXPECT_EQ(parse_campaign(base + "seed: 18446744073709551615\n", "c.yaml", ".").seed,
            18446744073709551615ull);
  EXPECT_NE(error_of("seed: 1e300\n").find("c.yaml:1:7: seed: '1e300' is not an integer"),
            std::string::npos)
      << error_of("seed: 1e300\n");
  EXPECT_NE(error_of("seed: 18446744073709551616\n")
                .find("seed: 18446744073709551616 is out of range (allowed [0, "
                      "18446744073709551615])"),
            std::string::npos);
  EXPECT_NE(error_of("seed: -1\n").find("seed: -1 is out of range"), std::string::npos);
  EXPECT_NE(error_of("seed: 1.0\n").find("seed: '1.0' is not an integer"), std::string::npos);
  EXPECT_NE(error_of("runs: 1e3\n").find("runs: '1e3' is not an integer"), std::string::npos);
  EXPECT_NE(error_of("runs: 100000001\n").find("runs: 100000001 is out of range"),
            std::string::npos);
  EXPECT_EQ(parse_campaign(base + "runs: 100000000\n", "c.yaml", ".").runs, 100000000u);
  // A seed parameter: integers only (a drawn 0.5 was read as seed 0).
  EXPECT_NE(error_of(base + "parameters: {seed: {uniform: [1, 2]}}\n")
                .find("parameters.seed: a seed is an integer"),
            std::string::npos);
  EXPECT_NE(error_of(base + "parameters: {seed: {choice: [1, 2.5]}}\n")
                .find("parameters.seed: '2.5' is not an integer"),
            std::string::npos);
}

TEST(Campaign, ParameterPathsAreCheckedInTheUsersWords) {
  const std::string base = "scenario: {duration: 1, phases: [[0, 1]]}\nparameters:\n";
  EXPECT_NE(error_of(base + "  vehicle.inertia[99999999999]: {uniform: [1, 2]}\n")
                .find("c.yaml:3:3: parameters.vehicle.inertia[99999999999]: index 99999999999 of "
                      "'inertia' is out of range"),
            std::string::npos)
      << error_of(base + "  vehicle.inertia[99999999999]: {uniform: [1, 2]}\n");
  EXPECT_NE(error_of(base + "  vehicle.inertia[3]: {uniform: [1, 2]}\n")
                .find("no element 3 in 'vehicle.inertia' (it has 3)"),
            std::string::npos);
  for (const char* bad : {"vehicle.inertia[01]", "vehicle..mass", "vehicle.mass.", ".mass",
                          "vehicle.inertia[-1]", "vehicle.inertia[]", "vehicle mass"}) {
    EXPECT_NE(
        error_of(base + "  \"" + bad + "\": {uniform: [1, 2]}\n").find("is not a scenario path"),
        std::string::npos)
        << bad << ": " << error_of(base + "  \"" + bad + "\": {uniform: [1, 2]}\n");
  }
  EXPECT_NE(error_of(base + "  duration.x: {uniform: [1, 2]}\n")
                .find("parameters.duration.x: 'duration' holds a value, not keys"),
            std::string::npos);
  // The same path twice: an error, not sampled twice.
  EXPECT_NE(error_of(base + "  vehicle.mass: {uniform: [0.7, 0.8]}\n  vehicle.mass: {uniform: "
                            "[0.7, 0.9]}\n")
                .find("c.yaml:4:3: parameters.vehicle.mass: given twice"),
            std::string::npos);
  // A name that is not a string (yaml-cpp's "bad conversion" named no file).
  EXPECT_NE(error_of("name: [a]\n").find("c.yaml:1:7: name: must be a string"), std::string::npos);
  EXPECT_NE(error_of("name: a/b\n").find("c.yaml:1:7: name: 'a/b' must not hold '/'"),
            std::string::npos);
  EXPECT_NE(error_of("base: [a]\n").find("c.yaml:1:7: base: must be a string"), std::string::npos);
  EXPECT_NE(error_of("scenario: 3\n").find("c.yaml:1:11: scenario: must be a mapping"),
            std::string::npos);
}

TEST(Campaign, AGridOfMoreCellsThanACampaignCanFlyIsRefused) {
  // 16 grid parameters of 16 values: 2^64 cells wrapped to 0 and run i % 0 died of SIGFPE.
  std::string yaml = "scenario: {duration: 1, phases: [[0, 1]]}\nparameters:\n";
  for (const char* key :
       {"vehicle.mass", "vehicle.inertia[0]", "vehicle.inertia[1]", "vehicle.inertia[2]",
        "model.mass", "model.c_lift", "model.c_drag", "duration", "fault.magnitude", "fault.start",
        "fault.end", "observer.alpha", "observer.beta", "initial.yaw", "rates.mocap",
        "log.decimation"}) {
    yaml += std::string("  ") + key +
            ": {grid: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]}\n";
  }
  const std::string msg = error_of(yaml);
  // 16^6 = 16.8 M cells are allowed, the seventh grid makes 268 M.
  EXPECT_NE(msg.find("c.yaml:9:24: parameters.model.c_drag: with this one, the 7 grid parameters "
                     "make more than 100000000 grid cells"),
            std::string::npos)
      << msg;
}

TEST(Campaign, ValueListsAreBoundedSoThatCheckingThemIsQuick) {
  // Each choice value is checked by building its scenario: a list is at most 1000 values, and all
  // lists together at most 10000.
  const std::string base = "scenario: {duration: 1, phases: [[0, 1]]}\nparameters:\n";
  const auto list = [](std::size_t n) {
    std::string v = "[";
    for (std::size_t i = 0; i < n; ++i) v += (i ? ", " : "") + std::to_string(i);
    return v + "]";
  };
  EXPECT_NE(error_of(base + "  log.decimation: {choice: " + list(1001) + "}\n")
                .find("parameters.log.decimation.choice: has 1001 values (allowed at most 1000)"),
            std::string::npos);
  // Eleven lists of 1000 (a repeated value is checked once).
  std::string many = base;
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, std::string>>{{"vehicle.mass", "0.8"},
                                                        {"vehicle.arm_length", "0.125"},
                                                        {"vehicle.motor_max_thrust", "7"},
                                                        {"vehicle.c_lift", "1.2"},
                                                        {"vehicle.c_drag", "0.04"},
                                                        {"model.mass", "0.8"},
                                                        {"model.c_lift", "1.2"},
                                                        {"model.c_drag", "0.04"},
                                                        {"observer.alpha", "1.3"},
                                                        {"observer.beta", "0.825"},
                                                        {"duration", "1"}}) {
    std::string values = "[";
    for (int i = 0; i < 1000; ++i) {
      if (i) values += ", ";
      values += value;
    }
    many += "  " + key + ": {choice: " + values + "]}\n";
  }
  EXPECT_NE(error_of(many).find("the parameters list 11000 values (allowed at most 10000 in all)"),
            std::string::npos)
      << error_of(many);
}

TEST(Campaign, AnInvalidChoiceOrGridCellIsNamedWhereTheCampaignFileWritesIt) {
  // The scenario built from the campaign was named by a line of a text the user never saw.
  const std::string base = "scenario: {duration: 1, phases: [[0, 1]]}\nparameters:\n";
  EXPECT_EQ(error_of(base + "  fault.type: {choice: [additive, sideways]}\n"),
            "c.yaml:3:35: parameters.fault.type: fault.type: 'sideways' is not one of: none, "
            "additive, effectiveness");
  EXPECT_EQ(
      error_of(base + "  vehicle.mass: {grid: [0.8, 2.5]}\n  vehicle.motor_max_thrust: {grid: "
                      "[7, 3]}\n"),
      "c.yaml:3:3: parameters: run 3 (vehicle.mass = 2.5, vehicle.motor_max_thrust = 3) is "
      "not a valid scenario: vehicle: the four motors (12 N) cannot lift the weight "
      "(24.525000000000002 N)");
}

TEST(Campaign, GradualFaultWithoutConvergenceTimeIsNotAFailure) {
  const Campaign c =
      parse_campaign("runs: 3\nscenario: {duration: 1, phases: [[0, 1]]}\n", "c.yaml", ".");
  std::vector<RunRow> rows(3);
  for (std::size_t i = 0; i < 3; ++i) {
    rows[i].sample.index = i;
    rows[i].phases.resize(1);
  }
  rows[0].convergence_time = 1.5;  // abrupt, converged
  rows[0].rms_error_ratio = 0.04;
  rows[1].rms_error_ratio = 0.05;  // gradual: no convergence time, an error
  // rows[2]: abrupt, not converged: neither
  const std::string csv = aggregate_csv(c, rows);
  EXPECT_NE(csv.find("\nconvergence_time,1.5,1.5,1.5,1.5,1,1\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nobserver_rms_error_ratio,0.045,0.04,0.05,0.05,2,1\n"), std::string::npos)
      << csv;
  // runs.csv: an empty cell for every null.
  const std::string line = runs_csv_row(c, rows[2]);
  EXPECT_EQ(line.substr(line.size() - 4), ",,,\n") << line;
}

TEST(Campaign, QuotedNumbersAreStringsAndRejected) {
  EXPECT_NE(error_of("runs: \"3\"\n").find("c.yaml:1:7: runs: must be an integer, not a string"),
            std::string::npos)
      << error_of("runs: \"3\"\n");
  EXPECT_NE(error_of("seed: '3'\n").find("seed: must be an integer, not a string"),
            std::string::npos);
  EXPECT_NE(error_of("parameters: {vehicle.mass: {uniform: [\"0.7\", 0.9]}}\n")
                .find("parameters.vehicle.mass: must be a number, not a string"),
            std::string::npos);
  EXPECT_NE(error_of("parameters: {vehicle.mass: {choice: [0.7, \"0.9\"]}}\n")
                .find("parameters.vehicle.mass: must be a number, not a string"),
            std::string::npos);
  // The inline scenario keeps its quotes through the campaign's re-emission.
  const std::string inline_quoted = error_of("scenario: {duration: \"20\"}\n");
  EXPECT_NE(inline_quoted.find("duration: must be a number, not a string"), std::string::npos)
      << inline_quoted;
  // A quoted word for a word field is fine.
  EXPECT_NO_THROW(
      parse_campaign("runs: 2\nparameters: {fault.type: {choice: [\"additive\", effectiveness]}}\n",
                     "c.yaml", "."));
}

TEST(Campaign, ResumingRefusesADirectoryOfAnotherCampaign) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("supertwist_campaign_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Campaign c = parse_campaign(kCampaign, "c.yaml", ".");
  prepare_campaign_dir(dir.string(), c);
  prepare_campaign_dir(dir.string(), c);  // same campaign: fine
  Campaign other = c;
  other.seed = 6;
  EXPECT_THROW(prepare_campaign_dir(dir.string(), other), ScenarioError);
  // Runs finish one by one; only a complete set is gathered.
  const std::vector<RunRow> first = run_campaign(dir.string(), c, {0, 1, 2}, 2);
  EXPECT_EQ(read_completed_runs(dir.string(), c).size(), 3u);
  EXPECT_EQ(finalize_campaign(dir.string(), c), 9u);
  EXPECT_FALSE(std::filesystem::exists(dir / "runs.csv"));
  run_campaign(dir.string(), c, campaign_indices(c, 1, 2), 1);
  run_campaign(dir.string(), c, {4, 6, 8, 10}, 2);
  EXPECT_EQ(finalize_campaign(dir.string(), c), 0u);
  EXPECT_TRUE(std::filesystem::exists(dir / "runs.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "aggregate.md"));
  std::filesystem::remove_all(dir);
}

std::filesystem::path fresh_dir(const std::string& tag) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("supertwist_campaign_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string refusal(const std::string& dir, const Campaign& c) {
  try {
    prepare_campaign_dir(dir, c);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Campaign, IdentityLeavesOutTheRunCountAndNothingElse) {
  const Campaign c = parse_campaign(kCampaign, "c.yaml", ".");
  Campaign more = c;
  more.runs = 50;
  EXPECT_EQ(more.canonical(), c.canonical());
  EXPECT_EQ(c.canonical().find("runs:"), std::string::npos);
  const std::filesystem::path dir = fresh_dir("identity");
  prepare_campaign_dir(dir.string(), c);
  EXPECT_EQ(refusal(dir.string(), more), "");
  Campaign seed = c;
  seed.seed = 6;
  EXPECT_NE(
      refusal(dir.string(), seed).find("campaign.txt has 'seed: 5', the campaign file 'seed: 6'"),
      std::string::npos);
  std::string text = kCampaign;
  text.replace(text.find("[0.7, 0.9]"), 10, "[0.7, 0.95]");
  EXPECT_NE(refusal(dir.string(), parse_campaign(text, "c.yaml", ".")).find("in parameters, "),
            std::string::npos);
  text = kCampaign;
  text.replace(text.find("end: 1.5"), 8, "end: 1.6");
  EXPECT_NE(
      refusal(dir.string(), parse_campaign(text, "c.yaml", ".")).find("in the base scenario, "),
      std::string::npos);
  text = kCampaign;
  text.replace(text.find("sensors.latency: {grid"), 22, "sensors.latency: {choice");
  EXPECT_NE(refusal(dir.string(), parse_campaign(text, "c.yaml", ".")), "");
  // A directory recorded with the run count in campaign.txt (as older versions wrote it) is the
  // same campaign; its campaign.txt is rewritten without it.
  std::string old = c.canonical();
  old.insert(old.find('\n') + 1, "runs: 12\n");
  std::ofstream(dir / "campaign.txt", std::ios::binary) << old;
  EXPECT_EQ(refusal(dir.string(), more), "");
  EXPECT_EQ(read_text(dir / "campaign.txt"), c.canonical());
  std::filesystem::remove_all(dir);
}

TEST(Campaign, GrowingFliesOnlyTheNewRunsAndShrinkingKeepsTheirFiles) {
  Campaign c = parse_campaign(kCampaign, "c.yaml", ".");
  c.runs = 4;
  const std::filesystem::path dir = fresh_dir("grow"), ref = fresh_dir("grow_ref");
  prepare_campaign_dir(dir.string(), c);
  run_campaign(dir.string(), c, campaign_indices(c, 0, 1), 2);
  ASSERT_EQ(finalize_campaign(dir.string(), c), 0u);
  Campaign grown = c;
  grown.runs = 6;
  prepare_campaign_dir(dir.string(), grown);
  EXPECT_EQ(read_completed_runs(dir.string(), grown).size(), 4u);
  EXPECT_EQ(finalize_campaign(dir.string(), grown), 2u);  // runs 4 and 5 missing
  run_campaign(dir.string(), grown, {4, 5}, 2);
  ASSERT_EQ(finalize_campaign(dir.string(), grown), 0u);
  prepare_campaign_dir(ref.string(), grown);
  run_campaign(ref.string(), grown, campaign_indices(grown, 0, 1), 1);
  ASSERT_EQ(finalize_campaign(ref.string(), grown), 0u);
  EXPECT_EQ(read_text(dir / "runs.csv"), read_text(ref / "runs.csv"));
  EXPECT_EQ(read_text(dir / "aggregate.csv"), read_text(ref / "aggregate.csv"));
  // Shrinking to 3: runs.csv holds runs 0-2; runs 3-5 stay in runs/ and are reported.
  Campaign fewer = c;
  fewer.runs = 3;
  prepare_campaign_dir(dir.string(), fewer);
  ASSERT_EQ(finalize_campaign(dir.string(), fewer), 0u);
  const std::string csv = read_text(dir / "runs.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);  // header + 3 rows
  EXPECT_EQ(csv, read_text(ref / "runs.csv").substr(0, csv.size()));
  EXPECT_EQ(runs_beyond(dir.string(), fewer), (std::vector<std::size_t>{3, 4, 5}));
  EXPECT_TRUE(runs_beyond(dir.string(), grown).empty());
  for (int i = 0; i < 6; ++i)
    EXPECT_TRUE(std::filesystem::exists(dir / "runs" / (std::to_string(i) + ".csv")));
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(ref);
}

TEST(Campaign, BaseIsRelativeToTheCampaignFilesFolder) {
  const std::filesystem::path dir = fresh_dir("base");
  std::filesystem::create_directories(dir / "campaigns");
  std::filesystem::create_directories(dir / "scenarios");
  std::ofstream(dir / "scenarios" / "b.yaml") << "duration: 3\nphases: [[0, 3]]\n";
  std::ofstream(dir / "campaigns" / "c.yaml") << "base: ../scenarios/b.yaml\nruns: 2\n";
  std::ofstream(dir / "campaigns" / "missing.yaml") << "base: b.yaml\nruns: 2\n";
  // Loaded from the working directory of the test, not the campaign's folder.
  const Campaign c = load_campaign((dir / "campaigns" / "c.yaml").string());
  EXPECT_EQ(scenario_for(c, sample_run(c, 0)).config.duration_s, 3.0);
  try {
    load_campaign((dir / "campaigns" / "missing.yaml").string());
    ADD_FAILURE() << "a missing base was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(
        std::string(e.what()).find(
            "missing.yaml:1:7: base: 'b.yaml' not found (relative to the campaign file's folder " +
            (dir / "campaigns").string() + ")"),
        std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Campaign, OverridesMergeIntoTheBaseAndArePartOfTheIdentity) {
  const std::filesystem::path dir = fresh_dir("overrides");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "b.yaml") << "duration: 3\nfault: {type: additive, magnitude: 1.0, start: 1, "
                                   "end: 2}\nphases: [[0, 3]]\n";
  std::ofstream(dir / "c.yaml") << "base: b.yaml\noverrides: {duration: 2, phases: [[0, 2]], "
                                   "fault: {magnitude: 0.5}}\nruns: 2\n";
  const Campaign c = load_campaign((dir / "c.yaml").string());
  const Scenario s = scenario_for(c, sample_run(c, 0));
  EXPECT_EQ(s.config.duration_s, 2.0);
  EXPECT_NE(c.base_yaml.find("magnitude: 0.5"), std::string::npos);
  EXPECT_NE(c.base_yaml.find("start: 1"),
            std::string::npos);  // the other fault keys are the base's
  std::ofstream(dir / "c2.yaml") << "base: b.yaml\nruns: 2\n";
  EXPECT_NE(load_campaign((dir / "c2.yaml").string()).canonical(), c.canonical());
  std::ofstream(dir / "bad.yaml") << "base: b.yaml\noverrides: {duration: -1}\n";
  EXPECT_THROW(load_campaign((dir / "bad.yaml").string()), ScenarioError);
  std::ofstream(dir / "list.yaml") << "base: b.yaml\noverrides: [1, 2]\n";
  EXPECT_THROW(load_campaign((dir / "list.yaml").string()), ScenarioError);
  std::filesystem::remove_all(dir);
}

TEST(Campaign, ARunFlownAloneHasTheMetricsOfItsCampaignRow) {
  const Campaign c = parse_campaign(kCampaign, "c.yaml", ".");
  for (std::size_t i : {2u, 7u}) {
    const RunRow row = run_campaign_run(c, i);
    const RunResult alone = run_scenario(scenario_for(c, sample_run(c, i)));
    ASSERT_EQ(alone.summary.phases.size(), row.phases.size());
    for (std::size_t p = 0; p < row.phases.size(); ++p) {
      EXPECT_EQ(alone.summary.phases[p].rms_ez, row.phases[p].rms_ez);
      EXPECT_EQ(alone.summary.phases[p].rms_e, row.phases[p].rms_e);
      EXPECT_EQ(alone.summary.phases[p].max_abs_ez, row.phases[p].max_abs_ez);
    }
    EXPECT_EQ(alone.summary.observer.convergence_time, row.convergence_time);
    EXPECT_EQ(alone.summary.crashed(), row.crashed);
  }
}

TEST(Campaign, IndicesOfShardsAndRanksPartitionTheRuns) {
  const Campaign c = parse_campaign("runs: 23\n", "c.yaml", ".");
  std::vector<int> seen(23, 0);
  for (std::size_t k = 0; k < 3; ++k) {
    for (std::size_t r = 0; r < 2; ++r) {
      for (std::size_t i : campaign_indices(c, k, 3, r, 2)) ++seen[i];
    }
  }
  for (int n : seen) EXPECT_EQ(n, 1);
  // The selection's own enumeration, from any start, agrees with owns() run by run.
  for (const RunSelection sel : {RunSelection{1, 3, 1, 2}, RunSelection{0, 1, 0, 1},
                                 RunSelection{4, 5, 0, 3}, RunSelection{22, 23, 0, 1}}) {
    for (std::size_t from = 0; from <= 24; ++from) {
      std::size_t expected = 23;
      for (std::size_t i = from; i < 23; ++i) {
        if (sel.owns(i)) {
          expected = i;
          break;
        }
      }
      EXPECT_EQ(sel.next(from, 23), expected)
          << sel.shard_k << "/" << sel.shard_n << " from " << from;
    }
  }
}

TEST(Campaign, ASectionTakesMappingsThatReplaceIt) {
  const Campaign c = parse_campaign(R"(
scenario: {duration: 1, phases: [[0, 1]]}
runs: 6
parameters:
  trajectory: {grid: [{type: hover}, {type: lemniscate, half_width: 1.5, period: 16, center: [0, 0, 1.2]}]}
  controller: {grid: [stc-sto, cascaded-pid, stc-sto]}
  observer: {choice: [{design: adaptive}]}
  trajectory.yaw: {choice: [0.5]}
)",
                                    "c.yaml", ".");
  ASSERT_EQ(c.parameters.size(), 4u);
  EXPECT_TRUE(c.parameters[0].mapping);
  EXPECT_FALSE(c.parameters[1].mapping);
  EXPECT_EQ(c.parameters[0].values[1],
            "{type: lemniscate, half_width: 1.5, period: 16, center: [0, 0, 1.2]}");
  EXPECT_EQ(c.grid_cells(), 6u);
  // A field after its section overrides the replaced section; the mapping replaces the whole
  // section (the base circle's radius is not kept: the lemniscate is given in full).
  for (std::size_t i = 0; i < 6; ++i) {
    const RunSample s = sample_run(c, i);
    const Scenario sc = scenario_for(c, s);
    EXPECT_EQ(sc.config.controller.observer.design, control::ObserverDesign::kAdaptive);
    if (i % 2 == 0) {
      EXPECT_EQ(sc.trajectory.kind, TrajectoryKind::kHover);
      EXPECT_EQ(sc.trajectory.hover_yaw, 0.5);
    } else {
      EXPECT_EQ(sc.trajectory.kind, TrajectoryKind::kLemniscate);
      EXPECT_EQ(sc.trajectory.lemniscate.half_width, 1.5);
      EXPECT_EQ(sc.trajectory.lemniscate.center.z(), 1.2);
      EXPECT_EQ(sc.trajectory.lemniscate.yaw, 0.5);
    }
    EXPECT_EQ(sc.config.controller_kind, i / 2 % 3 == 1 ? control::ControllerKind::kCascadedPid
                                                        : control::ControllerKind::kStcSto);
  }
  // The values are recorded as written, and the canonical text (the campaign's identity) has them.
  EXPECT_NE(c.canonical().find("trajectory: grid [{type: hover}, {type: lemniscate"),
            std::string::npos)
      << c.canonical();
  // A section takes mappings only, from a choice or a grid; a field takes scalars only.
  EXPECT_NE(error_of("parameters: {trajectory: {grid: [hover]}}\n")
                .find("c.yaml:1:34: parameters.trajectory: is a section of keys: its values must "
                      "be mappings"),
            std::string::npos)
      << error_of("parameters: {trajectory: {grid: [hover]}}\n");
  EXPECT_NE(error_of("parameters: {vehicle: {uniform: [1, 2]}}\n")
                .find("parameters.vehicle: is a section of keys: give {choice: [...]} or {grid"),
            std::string::npos);
  EXPECT_NE(error_of("parameters: {fault.type: {grid: [{type: additive}]}}\n")
                .find("parameters.fault.type: values must be scalars"),
            std::string::npos);
  // A mapping that makes an invalid section is named where the campaign file writes it.
  EXPECT_NE(error_of("parameters: {trajectory: {choice: [{type: lemniscate, radius: 2}]}}\n")
                .find("c.yaml:1:36: parameters.trajectory: "),
            std::string::npos)
      << error_of("parameters: {trajectory: {choice: [{type: lemniscate, radius: 2}]}}\n");
}

TEST(Campaign, TheCellTableHasMediansAndWorstsPerGridCell) {
  const Campaign c = parse_campaign(R"(
scenario: {duration: 1, phases: [[0, 1]]}
runs: 6
parameters:
  vehicle.mass: {uniform: [0.7, 0.9]}
  fault.magnitude: {grid: [0.5, 1.0]}
)",
                                    "c.yaml", ".");
  std::vector<RunRow> rows(6);
  for (std::size_t i = 0; i < 6; ++i) {
    rows[i].sample = sample_run(c, i);
    rows[i].phases.resize(1);
    rows[i].converged = i != 2;
    rows[i].rms_error_ratio = 0.01 * static_cast<double>(i + 1);
    rows[i].max_abs_ez_after_onset = 0.125 * static_cast<double>(i + 1);
    rows[i].max_abs_ez_after_removal = 0.0625 * static_cast<double>(i + 1);
  }
  rows[4].diverged = true;  // a failed run counts in `failed` only
  rows[5].max_abs_ez_after_removal.reset();
  CampaignAggregate agg(c);
  for (const RunRow& r : rows) agg.add(r);
  // Cell 0 (magnitude 0.5): runs 0, 2, 4 (4 failed): of 0 and 2, converged 1 of 2; ratios 0.01,
  // 0.03 (median: the lower, as the aggregate's nearest-rank p50), onset 0.125, 0.375, removal
  // 0.0625, 0.1875. Cell 1: runs 1, 3, 5; removal only 1 and 3.
  EXPECT_EQ(agg.cells_csv(),
            "fault.magnitude,runs,failed,abrupt,converged,rms_error_ratio_p50,rms_error_ratio_max,"
            "max_abs_ez_after_onset_p50,max_abs_ez_after_onset_max,max_abs_ez_after_removal_p50,"
            "max_abs_ez_after_removal_max\n"
            "0.5,3,1,2,1,0.01,0.03,0.125,0.375,0.0625,0.1875\n"
            "1.0,3,0,3,3,0.04,0.06,0.5,0.75,0.125,0.25\n");
  const std::string md = agg.markdown();
  EXPECT_NE(md.find("| fault.magnitude | runs | failed | converged | rms/size p50 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 0.5 | 3 | 1 | 1/2 | 0.01 | 0.03 | 0.125 | 0.375 | 0.0625 | 0.188 |\n"),
            std::string::npos)
      << md;
  // The aggregate's own rows for the new metrics: observer_converged is the converged fraction.
  EXPECT_NE(agg.csv().find("\nobserver_converged,0.8,1,1,1,5,1\n"), std::string::npos) << agg.csv();
  // Without a grid there is no cell table.
  const Campaign flat = parse_campaign("scenario: {duration: 1}\nruns: 2\n", "c.yaml", ".");
  CampaignAggregate none(flat);
  for (const RunRow& r : rows) none.add(r);
  EXPECT_EQ(none.cells_csv(), "");
  EXPECT_EQ(none.markdown().find("Per grid cell"), std::string::npos);
}

TEST(Campaign, RowsRoundTripTheResponseAndConvergenceColumns) {
  const Campaign c = parse_campaign(kCampaign, "c.yaml", ".");
  RunRow r = run_campaign_run(c, 3);
  ASSERT_TRUE(r.valid) << r.error;
  r.converged = false;
  r.max_abs_ez_after_onset = 0.125;
  r.max_abs_ez_after_removal.reset();
  RunRow back;
  ASSERT_TRUE(parse_runs_csv_row(c, runs_csv_row(c, r), back));
  EXPECT_EQ(back.converged, std::optional<bool>(false));
  EXPECT_EQ(back.max_abs_ez_after_onset, std::optional<double>(0.125));
  EXPECT_FALSE(back.max_abs_ez_after_removal.has_value());
}

TEST(Campaign, ParametersMayNameTheOptionalSectionsABaseLeavesOut) {
  // The base has no wind, battery or ground: their fields are still parameters, applied to the
  // base with every section written out; the campaign's identity is the base as it is.
  const Campaign c = parse_campaign(
      "scenario: {duration: 2, fault: {type: none}, vehicle: {c_lift: 0.01}}\nruns: 4\nseed: 2\n"
      "parameters:\n"
      "  wind.mean[0]: {uniform: [2, 3]}\n"
      "  wind.turbulence: {choice: [light, moderate]}\n"
      "  battery.enabled: {choice: [true, false]}\n"
      "  ground.height: {grid: [0, -1]}\n",
      "optional.yaml", ".");
  EXPECT_EQ(c.base_yaml.find("wind:"), std::string::npos);
  EXPECT_NE(c.full_yaml.find("wind:"), std::string::npos);
  bool battery_seen = false;
  for (std::size_t i = 0; i < 4; ++i) {
    const Scenario s = scenario_for(c, sample_run(c, i));
    EXPECT_GE(s.config.sim.wind.mean_mps.x(), 2.0);
    EXPECT_LE(s.config.sim.wind.mean_mps.x(), 3.0);
    EXPECT_NE(s.config.sim.wind.turbulence.level, sim::TurbulenceLevel::kNone);
    EXPECT_EQ(s.config.sim.ground.height_m, i % 2 == 0 ? 0.0 : -1.0);
    battery_seen = battery_seen || s.config.sim.battery.enabled;
  }
  EXPECT_TRUE(battery_seen);
}

}  // namespace
}  // namespace supertwist::experiment
