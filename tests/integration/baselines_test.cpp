// Every controller flies the paper's abrupt additive flight on the same simulator and
// inner loop, and the comparison says what the paper says.
#include <gtest/gtest.h>

#include <string>

#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"

namespace supertwist::experiment {
namespace {

Summary fly(const char* controller) {
  const std::string yaml =
      embedded_scenario_text("abrupt_additive") + "controller: " + controller + "\n";
  return run_scenario(parse_scenario(yaml, controller)).summary;
}

TEST(Baselines, EveryControllerFliesThePaperFlight) {
  const Summary sto = fly("stc-sto"), only = fly("stc-only"), pid = fly("cascaded-pid"),
                inertial = fly("inertial-sto");
  for (const Summary* s : {&sto, &only, &pid, &inertial}) {
    ASSERT_FALSE(s->crashed()) << s->scenario;
    ASSERT_EQ(s->phases.size(), 4u);
  }
  // Compensation is what makes the STC hold altitude through the fault (Remark 4).
  EXPECT_GT(only.phases[1].rms_ez, 10.0 * sto.phases[1].rms_ez);
  // The inertial-frame observer, given the same gains, compensates about as well on altitude.
  EXPECT_LT(inertial.phases[1].rms_ez, 2.0 * sto.phases[1].rms_ez);
  // PX4's cascaded PID rejects a constant loss with its velocity integrator; it has no estimate.
  EXPECT_LT(pid.phases[2].rms_ez, 0.01);
  EXPECT_TRUE(pid.observer.windows.empty());
  EXPECT_FALSE(sto.observer.windows.empty());
}

}  // namespace
}  // namespace supertwist::experiment
