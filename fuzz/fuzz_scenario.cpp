// Fuzz target: the scenario loader (experiment::parse_scenario) on arbitrary (mutated) YAML.
//
// ScenarioError is the one clean failure. Anything else — a crash, a leak, UB, or another
// exception type escaping parse_scenario — is a bug: libFuzzer reports an uncaught exception as
// a crash ("deadly signal"), and so does an abort() below.
//
// Properties of an accepted scenario: it validates (ClosedLoopConfig::validate does not throw);
// the controller it names and its trajectory can be built; emit_scenario() of it loads back and
// emits the same text (the documented round trip).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "supertwist/control/baselines/cascaded_pid_controller.hpp"
#include "supertwist/control/baselines/outer_loop_controller.hpp"
#include "supertwist/experiment/scenario.hpp"

namespace {
[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_scenario: property violated: %s: %s\n", what, detail.c_str());
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace supertwist;
  const std::string text(reinterpret_cast<const char*>(data), size);
  experiment::Scenario s;
  try {
    s = experiment::parse_scenario(text, "<fuzz>");
  } catch (const experiment::ScenarioError&) {
    return 0;  // the expected, clean rejection
  }
  try {
    s.config.validate();
    (void)control::make_outer_loop_controller(s.config.controller_kind, s.config.controller,
                                              s.config.pid);
    (void)s.trajectory.make();
  } catch (const std::exception& e) {
    fail("an accepted scenario does not build", e.what());
  }
  const std::string emitted = experiment::emit_scenario(s);
  std::string again;
  try {
    again = experiment::emit_scenario(experiment::parse_scenario(emitted, "<emitted>"));
  } catch (const std::exception& e) {
    fail("emit_scenario() output does not load back", e.what());
  }
  if (again != emitted) fail("emit/parse round trip is not exact", emitted + "\n---\n" + again);
  return 0;
}
