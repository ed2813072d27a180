#include "supertwist/experiment/results_writer.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "supertwist/experiment/runner.hpp"
#include "supertwist/record/log_csv.hpp"

namespace supertwist::experiment {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path scratch(const char* name) {
  const fs::path dir =
      fs::temp_directory_path() / ("supertwist_writer_" + std::to_string(::getpid()) + name);
  fs::remove_all(dir);
  return dir;
}

TEST(ResultsWriter, WritesAllFilesAndLeavesNoTemporariesOrOtherFilesTouched) {
  const fs::path dir = scratch("ok");
  fs::create_directories(dir);
  std::ofstream(dir / "notes.txt") << "mine";
  write_files_atomically(dir.string(), {{"a.txt", "alpha"}, {"b.txt", "beta"}});
  EXPECT_EQ(read(dir / "a.txt"), "alpha");
  EXPECT_EQ(read(dir / "b.txt"), "beta");
  EXPECT_EQ(read(dir / "notes.txt"), "mine");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  EXPECT_EQ(entries, 3);
  fs::remove_all(dir);
}

TEST(ResultsWriter, FailureKeepsThePreviousCompleteResult) {
  const fs::path dir = scratch("fail");
  fs::create_directories(dir);
  write_files_atomically(dir.string(), {{"summary.json", "old"}});
  // A name that cannot be created (a directory is in the way of the rename target's parent).
  EXPECT_THROW(write_files_atomically(dir.string(), {{"summary.json", "new"}, {"sub/x.txt", "y"}}),
               OutputError);
  EXPECT_EQ(read(dir / "summary.json"), "old");
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  fs::remove_all(dir);
}

// Regression: the old marker (last file) stayed in place while the other files were
// replaced, so a writer stopped between two renames left new files beside an old summary.json
// that vouched for them. Here the second rename fails (a directory is in its way); a SIGKILL at
// that moment is the same state.
TEST(ResultsWriter, StopBetweenRenamesLeavesNoMarkerBesideNewFiles) {
  const fs::path dir = scratch("marker");
  fs::create_directories(dir);
  write_files_atomically(dir.string(), {{"log.csv", "old log"}, {"summary.json", "old summary"}});
  fs::create_directories(dir / "scenario.yaml" / "in_the_way");
  EXPECT_THROW(write_files_atomically(dir.string(), {{"log.csv", "new log"},
                                                     {"scenario.yaml", "new"},
                                                     {"summary.json", "new summary"}}),
               OutputError);
  EXPECT_FALSE(fs::exists(dir / "summary.json")) << "an old marker beside a replaced log.csv";
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  fs::remove_all(dir);
}

// Regression: each killed run left its .NAME.tmp.PID behind for good (a new PID each
// time). The next write of NAME removes those of dead processes, and only those.
TEST(ResultsWriter, RemovesTemporariesOfDeadWritersOnly) {
  const fs::path dir = scratch("stale");
  fs::create_directories(dir);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // reaped: its PID names no process now
  const std::string dead = std::to_string(child);
  const std::string alive = std::to_string(::getppid());
  std::ofstream(dir / (".log.csv.tmp." + dead)) << "half";
  std::ofstream(dir / (".log.csv.tmp." + alive)) << "someone else, still writing";
  std::ofstream(dir / (".other.csv.tmp." + dead)) << "not a name we write";
  std::ofstream(dir / ".log.csv.tmp.notapid") << "not ours";
  write_files_atomically(dir.string(), {{"log.csv", "new"}});
  EXPECT_EQ(read(dir / "log.csv"), "new");
  EXPECT_FALSE(fs::exists(dir / (".log.csv.tmp." + dead)));
  EXPECT_TRUE(fs::exists(dir / (".log.csv.tmp." + alive)));
  EXPECT_TRUE(fs::exists(dir / (".other.csv.tmp." + dead)));
  EXPECT_TRUE(fs::exists(dir / ".log.csv.tmp.notapid"));
  fs::remove_all(dir);
}

TEST(ResultsWriter, UncreatableDirectoryIsAnOutputErrorNamingIt) {
  try {
    ensure_directory("/proc/supertwist_cannot_be_here");
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/supertwist_cannot_be_here"), std::string::npos);
  }
}

// A streamed log.csv is the same file, byte for byte, as the one written from the log in memory,
// and nothing of it is left when the run is abandoned before the commit.
TEST(ResultsWriter, StreamedLogIsTheInMemoryLogByteForByteAndAbandonedLeavesNothing) {
  const fs::path dir = scratch("stream");
  const Scenario s = parse_scenario(
      "duration: 8\nfault: {type: additive, start: 2, end: 6}\nlog: {decimation: 3}\n", "s.yaml");
  const RunResult kept = run_scenario(s);
  {
    StreamedLogFile log(dir.string());
    const RunResult streamed = run_scenario(s, {&log});
    EXPECT_TRUE(streamed.log.rows.empty());
    EXPECT_EQ(streamed.summary.rows, kept.log.rows.size());
    write_run_results(log, s, streamed.summary, false);
  }
  EXPECT_EQ(read(dir / "log.csv"), record::log_csv(kept.log));
  EXPECT_EQ(read(dir / "summary.json"), summary_json(kept.summary, false));
  {
    StreamedLogFile abandoned(dir.string());
    for (const record::LogRow& r : kept.log.rows) abandoned.on_row(r);
    EXPECT_TRUE(fs::exists(abandoned.temp_path()));
  }  // e.g. the flight threw
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  EXPECT_EQ(read(dir / "log.csv"), record::log_csv(kept.log));  // the earlier result stands
  fs::remove_all(dir);
}

}  // namespace
}  // namespace supertwist::experiment
