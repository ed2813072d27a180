// The PX4 sample logs the ULog and replay tests read, from the folder of the CMake cache variable
// SUPERTWIST_ULOG_DATA (compiled in by the test's CMakeLists); a test skips when its log is absent.
#pragma once

#include <filesystem>
#include <string>

namespace supertwist::test {

inline std::string sample_log(const std::string& name) {
  return std::string(SUPERTWIST_ULOG_DATA) + "/" + name;
}

}  // namespace supertwist::test

/// Skips the test (GTEST_SKIP) when the sample log `file` is absent.
#define SUPERTWIST_SKIP_WITHOUT_SAMPLE_LOG(file)                        \
  if (!std::filesystem::exists(supertwist::test::sample_log(file))) {   \
    GTEST_SKIP() << "sample log " << supertwist::test::sample_log(file) \
                 << " absent (SUPERTWIST_ULOG_DATA)";                   \
  }
