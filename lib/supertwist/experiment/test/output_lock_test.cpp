// The output directory's lock, within one process: flock(2) locks belong to an open file, so two
// OutputLocks of one directory conflict here as they do between processes (tests/cli/
// output_lock.sh runs real concurrent commands).
#include "supertwist/experiment/output_lock.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>

#include "supertwist/experiment/results_writer.hpp"

namespace supertwist::experiment {
namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("supertwist_lock_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p.string();
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const OutputError& e) {
    return e.what();
  }
  return "";
}

TEST(OutputLock, ASecondWriterIsRefusedUntilTheFirstIsDone) {
  const std::string dir = scratch("exclusive");
  {
    const OutputLock first = OutputLock::exclusive(dir);
    EXPECT_TRUE(first.held());
    EXPECT_TRUE(fs::is_regular_file(dir + "/.supertwist.lock"));
    EXPECT_EQ(error_of([&] { (void)OutputLock::exclusive(dir); }),
              dir + ": is being written by another supertwist process (it holds " + dir +
                  "/.supertwist.lock); wait for it to finish, or give another --out");
    // A campaign or a reader cannot join a directory a run writes.
    EXPECT_NE(error_of([&] {
                (void)OutputLock::campaign(
                    dir, [] {}, 0.1);
              }).find("is being written by another supertwist process"),
              std::string::npos);
    EXPECT_NE(error_of([&] { (void)OutputLock::reader(dir); }).find("is being written"),
              std::string::npos);
  }
  EXPECT_TRUE(OutputLock::exclusive(dir).held());  // released with its holder
  fs::remove_all(dir);
}

TEST(OutputLock, ProcessesOfOneCampaignShareItAndOthersAreRefused) {
  const std::string dir = scratch("campaign");
  int prepared = 0;
  const auto prepare = [&] {
    ++prepared;
    if (!fs::exists(dir + "/campaign.txt")) std::ofstream(dir + "/campaign.txt") << "one\n";
    std::ifstream in(dir + "/campaign.txt");
    std::string text;
    std::getline(in, text);
    if (text != "one") throw std::runtime_error("another campaign");
  };
  const OutputLock a = OutputLock::campaign(dir, prepare);
  const OutputLock b = OutputLock::campaign(dir, prepare);  // a shard of the same campaign joins
  EXPECT_TRUE(a.held());
  EXPECT_TRUE(b.held());
  EXPECT_EQ(prepared, 2);  // each checked the directory's campaign
  EXPECT_NE(error_of([&] { (void)OutputLock::exclusive(dir); }).find("is being written"),
            std::string::npos);
  // Another campaign is refused by its check (run under the shared lock).
  std::ofstream(dir + "/campaign.txt") << "two\n";
  EXPECT_THROW((void)OutputLock::campaign(dir, prepare), std::runtime_error);
  fs::remove_all(dir);
}

TEST(OutputLock, AFailedCheckReleasesTheLock) {
  const std::string dir = scratch("failed");
  EXPECT_THROW((void)OutputLock::campaign(dir, [] { throw std::runtime_error("no"); }),
               std::runtime_error);
  EXPECT_TRUE(OutputLock::exclusive(dir).held());
  fs::remove_all(dir);
}

TEST(OutputLock, AHeldDirectoryIsWaitedForOnlyBriefly) {
  const std::string dir = scratch("wait");
  const OutputLock run = OutputLock::exclusive(dir);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(error_of([&] {
              (void)OutputLock::campaign(
                  dir, [] {}, 0.3);
            }).find("is being written"),
            std::string::npos);
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(waited, 0.3);
  EXPECT_LT(waited, 2.0);
  fs::remove_all(dir);
}

TEST(OutputLock, AReaderOfAMissingDirectoryHoldsNothingAndCreatesNothing) {
  const std::string dir = scratch("missing");
  EXPECT_FALSE(OutputLock::reader(dir).held());
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace supertwist::experiment
