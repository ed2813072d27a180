// The files a user gives: only regular files of at most 1 MiB of UTF-8 text, and strict YAML.
#include "supertwist/experiment/input_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "supertwist/experiment/campaign.hpp"
#include "supertwist/experiment/scenario.hpp"

namespace supertwist::experiment {
namespace {

namespace fs = std::filesystem;

/// A scratch folder, removed at the end of the test.
class Scratch {
 public:
  Scratch() : dir_(fs::temp_directory_path() / ("supertwist_input_" + std::to_string(::getpid()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Scratch() { fs::remove_all(dir_); }
  [[nodiscard]] std::string file(const std::string& name, const std::string& text) const {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  [[nodiscard]] std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::string scenario_error(const std::string& yaml) {
  return error_of([&] { (void)parse_scenario(yaml, "s.yaml"); });
}

TEST(InputFile, OnlyRegularFilesAreRead) {
  const Scratch w;
  // A FIFO without a writer: opening it must not wait, and it is refused.
  const std::string fifo = w.path("fifo.yaml");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(error_of([&] { (void)load_scenario(fifo); }),
            fifo + ": is a FIFO, not a scenario file (only a regular file is read)");
  // Devices that never end (/dev/zero has no NUL-free check to stop it: it is never read).
  EXPECT_EQ(error_of([] { (void)load_scenario("/dev/zero"); }),
            "/dev/zero: is a character device, not a scenario file (only a regular file is read)");
  EXPECT_EQ(
      error_of([] { (void)load_campaign("/dev/urandom"); }),
      "/dev/urandom: is a character device, not a campaign file (only a regular file is read)");
  EXPECT_EQ(error_of([&] { (void)load_scenario(w.path("")); }),
            w.path("") + ": is a directory, not a scenario file");
  // A campaign's base goes through the same reader.
  const std::string c = w.file("c.yaml", "base: /dev/zero\n");
  EXPECT_NE(error_of([&] {
              (void)load_campaign(c);
            }).find("/dev/zero: is a character device, not a scenario file"),
            std::string::npos)
      << error_of([&] { (void)load_campaign(c); });
}

TEST(InputFile, FilesAboveTheSizeLimitAreRefusedBeforeParsing) {
  const Scratch w;
  // 1 MiB of comments is allowed (and parses to the defaults); one byte more is not.
  std::string text = "duration: 1\nphases: [[0, 1]]\n";
  text += '#';  // appended piece by piece: GCC 12's -Wrestrict misfires on "#" + std::string
  text.append(kMaxInputBytes - text.size() - 1, 'x');
  text += '\n';
  ASSERT_EQ(text.size(), kMaxInputBytes);
  const std::string ok = w.file("ok.yaml", text);
  EXPECT_EQ(load_scenario(ok).config.duration_s, 1.0);
  const std::string big = w.file("big.yaml", text + "\n");
  EXPECT_EQ(
      error_of([&] { (void)load_scenario(big); }),
      big +
          ": is 1048577 bytes (1.0 MiB), more than the 1048576 bytes (1.0 MiB) a scenario file "
          "may hold");
  // 28 MB of keys took 35 s and 2.4 GB to fail: now refused from its size alone.
  std::string keys;
  for (int i = 0; keys.size() < 28'000'000; ++i) {
    keys += 'k';
    keys += std::to_string(i);
    keys += ": 1\n";
  }
  const std::string many = w.file("many.yaml", keys);
  EXPECT_NE(error_of([&] {
              (void)load_campaign(many);
            }).find("more than the 1048576 bytes (1.0 MiB) a campaign file may hold"),
            std::string::npos);
}

TEST(InputFile, TextMustBeUtf8) {
  const Scratch w;
  const std::string f = w.file("latin1.yaml", "duration: 1\nname: caf\xe9\n");
  EXPECT_EQ(error_of([&] { (void)load_scenario(f); }),
            f + ":2:10: is not UTF-8 text (byte 0xe9; YAML files are UTF-8)");
  EXPECT_EQ(first_invalid_utf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x9a\x81"), std::string::npos);
  EXPECT_EQ(first_invalid_utf8("a\xc0\xaf"), 1u);         // overlong '/'
  EXPECT_EQ(first_invalid_utf8("ab\xed\xa0\x80"), 2u);    // a surrogate
  EXPECT_EQ(first_invalid_utf8("\xf4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(first_invalid_utf8("abc\xe2\x82"), 3u);       // cut short
  const std::string nul = w.file("nul.yaml", std::string("duration: 1\n\0", 13));
  EXPECT_EQ(error_of([&] { (void)load_scenario(nul); }),
            nul + ": is not a text file (contains NUL bytes)");
}

TEST(StrictYaml, DuplicateKeysAreErrorsAtAnyDepth) {
  // yaml-cpp keeps both and returns the first: "duration: 10" then "duration: 20" flew 10 s.
  EXPECT_EQ(scenario_error("duration: 10\nduration: 20\n"),
            "s.yaml:2:1: duration: given twice in this mapping (each key once; the first is at "
            "line 1)");
  EXPECT_EQ(scenario_error("vehicle:\n  mass: 0.8\n  inertia: [0.01, 0.01, 0.02]\n  mass: 0.9\n"),
            "s.yaml:4:3: vehicle.mass: given twice in this mapping (each key once; the first is "
            "at line 2)");
  EXPECT_NE(scenario_error("motor_faults:\n  - {motor: 1, dk: 0.1, dk: 0.2}\n")
                .find("s.yaml:2:25: motor_faults[0].dk: given twice"),
            std::string::npos)
      << scenario_error("motor_faults:\n  - {motor: 1, dk: 0.1, dk: 0.2}\n");
  // A quoted and a plain spelling of one key are the same key.
  EXPECT_NE(
      scenario_error("duration: 10\n\"duration\": 20\n").find("s.yaml:2:1: duration: given twice"),
      std::string::npos);
  // In a campaign: its own keys, the inline scenario, the parameters.
  const auto campaign_error = [](const std::string& yaml) {
    return error_of([&] { (void)parse_campaign(yaml, "c.yaml", "."); });
  };
  EXPECT_NE(campaign_error("runs: 2\nruns: 3\n").find("c.yaml:2:1: runs: given twice"),
            std::string::npos);
  EXPECT_NE(campaign_error("scenario: {duration: 1, duration: 2}\n")
                .find("c.yaml:1:25: scenario.duration: given twice"),
            std::string::npos)
      << campaign_error("scenario: {duration: 1, duration: 2}\n");
}

TEST(StrictYaml, ASecondDocumentTagsAndNonScalarKeysAreErrors) {
  EXPECT_EQ(scenario_error("duration: 2\n---\nduration: 3\n"),
            "s.yaml:3:1: (top level): a second YAML document (after '---'); a file holds one "
            "scenario or campaign");
  EXPECT_NE(scenario_error("duration: 2\n---\n").find("a second YAML document"), std::string::npos);
  // "..." ends the one document: nothing after it, so it is allowed.
  EXPECT_EQ(scenario_error("duration: 2\nphases: [[0, 2]]\n...\n"), "");
  EXPECT_EQ(scenario_error("duration: !foo 2\n"),
            "s.yaml:1:11: duration: tag '!foo' is not supported (write the value without a tag)");
  EXPECT_NE(
      scenario_error("name: !!str 5\n").find("s.yaml:1:7: name: tag '!!str' is not supported"),
      std::string::npos);
  EXPECT_NE(scenario_error("vehicle: !!map {mass: 1}\n").find("tag '!!map' is not supported"),
            std::string::npos);
  EXPECT_NE(scenario_error("? [a]\n: 1\n").find("(top level): a key must be a plain name"),
            std::string::npos);
  // A quoted string keeps working (it is tagged "!" by yaml-cpp, not by the user).
  EXPECT_EQ(scenario_error("name: \"quoted\"\nduration: 2\nphases: [[0, 2]]\n"), "");
}

TEST(StrictYaml, AliasesThatExpandBeyondTheLimitAreRefused) {
  std::string yaml = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char k = 'b'; k <= 'g'; ++k) {
    yaml += std::string(1, k) + ": &" + k + " [";
    for (int i = 0; i < 10; ++i)
      yaml += std::string(i ? ", " : "") + "*" + static_cast<char>(k - 1);
    yaml += "]\n";
  }
  const std::string msg = scenario_error(yaml);  // 10^7 values once expanded
  EXPECT_NE(msg.find("the file holds more than 1048576 values once its aliases (*name) are "
                     "expanded"),
            std::string::npos)
      << msg;
}

TEST(StrictYaml, TextsOnWhichYamlCppsParserStallsAreSyntaxErrors) {
  // yaml-cpp 0.7's LoadAll() never returns on these (its parser reports an empty document without
  // consuming the ',', for ever); the first was found by the scenario fuzzer.
  EXPECT_EQ(scenario_error(" ,b\n"), "s.yaml:1:2: not valid YAML: unexpected ','");
  EXPECT_EQ(scenario_error(",\n"), "s.yaml:1:1: not valid YAML: unexpected ','");
  EXPECT_EQ(scenario_error("# Paper\n# removed at 45 s start: 15\n  end: 45\n ,ramp: 15  # and\n"
                           "compensation: {on: 0, off: 30}\n"),
            "s.yaml:4:2: not valid YAML: unexpected ','");
  // Where yaml-cpp itself reports the error, its message stands.
  EXPECT_EQ(scenario_error("fault:\n  start: 15\n ,ramp: 15\n"),
            "s.yaml:3:2: not valid YAML: end of map not found");
  // What is not stalled keeps its meaning: a comma inside a plain scalar, a second document.
  EXPECT_EQ(scenario_error("name: a ,b\nduration: 2\nphases: [[0, 2]]\n"), "");
  EXPECT_NE(scenario_error("duration: 2\n...\nduration: 3\n").find("a second YAML document"),
            std::string::npos);
}

TEST(StrictYaml, AnAliasInsideTheValueItNamesIsALoopAndRefused) {
  // yaml-cpp accepts `&x [1, *x]` as a list that contains itself; walking it descended until the
  // stack overflowed. The line and column are the anchor's (yaml-cpp keeps no position for the
  // alias itself); the path is where the alias is.
  for (const char* yaml : {"a: &x [1, *x]\n", "a: &x {b: [2, {c: *x}]}\n", "&x [*x]\n"}) {
    const std::string msg = scenario_error(yaml);
    EXPECT_NE(msg.find("an alias (*name) inside the value it names"), std::string::npos)
        << yaml << ": " << msg;
  }
  EXPECT_NE(scenario_error("a: &x [1, *x]\n").find("s.yaml:1:4: a[1]: an alias"), std::string::npos)
      << scenario_error("a: &x [1, *x]\n");
}

TEST(StrictYaml, AliasesAreCountedExpandedAndCheckedInside) {
  // 10^5 values once expanded (under the limit): accepted as YAML, then refused as a scenario for
  // the unknown key, which names where it is.
  std::string yaml = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char k = 'b'; k <= 'e'; ++k) {
    yaml += std::string(1, k) + ": &" + k + " [";
    for (int i = 0; i < 10; ++i)
      yaml += std::string(i ? ", " : "") + "*" + static_cast<char>(k - 1);
    yaml += "]\n";
  }
  const std::string msg = scenario_error(yaml + "duration: 2\n");
  EXPECT_EQ(msg.find("more than 1048576 values"), std::string::npos) << msg;
  EXPECT_NE(msg.find("s.yaml:1:1: a: unknown key"), std::string::npos) << msg;
  // A tag or a repeated key behind an alias is found where the anchor wrote it.
  EXPECT_NE(scenario_error("a: &x [1, !!str 2]\nb: *x\n").find("s.yaml:1:11: a[1]: tag '!!str'"),
            std::string::npos);
  EXPECT_NE(scenario_error("a: &x {k: 1, k: 2}\nb: [*x, *x]\n").find("a.k: given twice"),
            std::string::npos);
}

TEST(StrictYaml, NamesAreUtf8AndSafeAsFolderNames) {
  // A name is checked when the scenario is read (a bad one failed only when summary.json was
  // written, after the flight); it names a folder under compare and paper.
  EXPECT_EQ(scenario_error("name: caf\xc3\xa9\nduration: 2\nphases: [[0, 2]]\n"), "");
  EXPECT_NE(
      scenario_error("name: ../up\n").find("s.yaml:1:7: name: '../up' must not start with '.'"),
      std::string::npos);
  EXPECT_NE(scenario_error("name: a/b\n").find("name: 'a/b' must not hold '/'"), std::string::npos);
  EXPECT_NE(scenario_error("name: \"a\\tb\"\n").find("name: holds a control character"),
            std::string::npos);
  EXPECT_NE(scenario_error("name: \"\"\n").find("name: must not be empty"), std::string::npos);
  EXPECT_NE(scenario_error("name: " + std::string(101, 'n') + "\n")
                .find("name: is 101 bytes long (allowed at most 100)"),
            std::string::npos);
  EXPECT_EQ(scenario_error("description: \"two\\nlines\"\nduration: 2\nphases: [[0, 2]]\n"), "");
}

TEST(StrictYaml, IntegersOutOfRangeAreSaidSo) {
  EXPECT_EQ(scenario_error("seed: 18446744073709551616\n"),
            "s.yaml:1:7: seed: 18446744073709551616 is out of range (allowed [0, "
            "9223372036854775807])");
  EXPECT_EQ(scenario_error("seed: 1e3\n"), "s.yaml:1:7: seed: '1e3' is not an integer");
  EXPECT_EQ(parse_scenario("seed: 9007199254740993\n", "s.yaml").config.seed, 9007199254740993ull);
}

}  // namespace
}  // namespace supertwist::experiment
