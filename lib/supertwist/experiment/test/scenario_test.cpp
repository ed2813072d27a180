#include "supertwist/experiment/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace supertwist::experiment {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    parse_scenario(yaml, "test.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, EmptyMappingGivesThePapersDefaults) {
  const Scenario s = parse_scenario("{}", "test.yaml");
  EXPECT_DOUBLE_EQ(s.config.duration_s, 60.0);
  EXPECT_EQ(s.config.sim.rates.controller_hz, 200);
  EXPECT_EQ(s.config.sim.rates.mocap_hz, 120);
  EXPECT_DOUBLE_EQ(s.config.controller.observer.alpha, 1.30);
  EXPECT_DOUBLE_EQ(s.config.controller.observer.beta, 0.825);
  EXPECT_DOUBLE_EQ(s.config.controller.controller.lambda.z(), 4.0);
  EXPECT_DOUBLE_EQ(s.config.controller.controller.k2.z(), 1.1 * 0.05);
  EXPECT_DOUBLE_EQ(s.config.controller.model.aero.c_lift, 1.2);
  EXPECT_DOUBLE_EQ(s.config.controller.model.mass_kg, s.config.sim.vehicle.mass_kg);
  EXPECT_NEAR(s.config.controller.normalizer.hover_thrust, 0.8 * 9.81 / 28.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.config.compensation.t_off_s, 30.0);
  EXPECT_EQ(s.config.fault.type, fault::FaultType::kNone);
  ASSERT_EQ(s.phases.size(), 4u);
  EXPECT_DOUBLE_EQ(s.phases[3].t1, 60.0);
  // The initial position is resolved to the trajectory's start, x_d(0) = [1, 0, 1.5].
  EXPECT_LT((s.config.initial.position - Vec3(1.0, 0.0, 1.5)).norm(), 1e-15);
}

TEST(Scenario, ShippedScenariosLoadWithThePapersFaults) {
  const Scenario a =
      parse_scenario(embedded_scenario_text("abrupt_additive"), "abrupt_additive.yaml");
  EXPECT_EQ(a.config.fault.type, fault::FaultType::kAdditive);
  EXPECT_DOUBLE_EQ(a.config.fault.profile.magnitude, 1.0);
  EXPECT_DOUBLE_EQ(a.config.fault.profile.ramp_s, 0.1);
  const Scenario g = parse_scenario(embedded_scenario_text("gradual_effectiveness"), "g.yaml");
  EXPECT_EQ(g.config.fault.type, fault::FaultType::kEffectiveness);
  EXPECT_DOUBLE_EQ(g.config.fault.profile.magnitude, 0.10);
  EXPECT_DOUBLE_EQ(g.config.fault.profile.ramp_s, 15.0);
  const Scenario n = parse_scenario(embedded_scenario_text("nominal"), "n.yaml");
  EXPECT_EQ(n.config.fault.type, fault::FaultType::kNone);
  // And the files on disk are the embedded ones.
  for (const char* name : {"abrupt_additive", "gradual_additive", "abrupt_effectiveness",
                           "gradual_effectiveness", "nominal"}) {
    const Scenario from_file =
        load_scenario(std::string(SUPERTWIST_SOURCE_DIR) + "/scenarios/paper/" + name + ".yaml");
    EXPECT_EQ(emit_scenario(from_file),
              emit_scenario(parse_scenario(embedded_scenario_text(name), "x")));
  }
}

TEST(Scenario, ResolvedScenarioRoundTripsByteForByte) {
  const std::string custom = R"(
name: custom
seed: 42
duration: 20
rates: {physics: 2000, controller: 250}
vehicle: {mass: 0.9, c_lift: 1.0}
model: {c_drag: 0.05}
observer: {f1_bar: 0.5}
stc: {d1: [0.2, 0.2, 0.1], max_tilt_deg: 30}
controller: inertial-sto
pid: {vel_i: [0.5, 0.5, 2.5]}
trajectory: {type: lemniscate, half_width: 1.5, period: 12}
fault: {type: effectiveness, shape: gradual, magnitude: 0.15, start: 5, end: 15}
compensation: {on: 0, off: never}
motor_faults:
  - {motor: 2, dk: 0.3, start: 8, end: 12, ramp: 0.2}
phases: [[0, 5], [5, 12], [12, 20]]
sensors: {velocity_noise: 0.02, latency: 0.02}
)";
  const Scenario s = parse_scenario(custom, "custom.yaml");
  const std::string once = emit_scenario(s);
  const Scenario again = parse_scenario(once, "resolved.yaml");
  EXPECT_EQ(emit_scenario(again), once);
  EXPECT_TRUE(std::isinf(again.config.compensation.t_off_s));
  EXPECT_DOUBLE_EQ(again.config.motor_faults.dk[1].magnitude, 0.3);
  EXPECT_DOUBLE_EQ(again.config.controller.observer.alpha, 1.5 * std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(again.config.controller.model.mass_kg, 0.9);  // follows the vehicle
  EXPECT_DOUBLE_EQ(again.config.controller.model.aero.c_drag, 0.05);
  EXPECT_DOUBLE_EQ(again.config.controller.model.aero.c_lift, 1.0);
  EXPECT_DOUBLE_EQ(again.config.fault.profile.ramp_s, 5.0);  // gradual default: half the window
  EXPECT_EQ(again.trajectory.kind, TrajectoryKind::kLemniscate);
  const std::string shipped =
      emit_scenario(parse_scenario(embedded_scenario_text("abrupt_additive"), "a"));
  EXPECT_EQ(emit_scenario(parse_scenario(shipped, "b")), shipped);
}

TEST(Scenario, ObserverDesignAdaptiveIsReadWrittenAndOnlyForItsDesign) {
  // The paper's design writes no adaptive key (its resolved scenario is as before).
  const std::string paper = emit_scenario(parse_scenario("duration: 5\n", "p.yaml"));
  EXPECT_EQ(paper.find("design:"), std::string::npos);
  EXPECT_EQ(paper.find("gain_min"), std::string::npos);
  const Scenario s = parse_scenario(
      "observer: {design: adaptive, gain_max: 50, implicit: false, motor_time_constant: 0.03}\n",
      "a.yaml");
  const control::ObserverParams& o = s.config.controller.observer;
  EXPECT_EQ(o.design, control::ObserverDesign::kAdaptive);
  EXPECT_EQ(o.adaptive.gain_max, 50.0);
  EXPECT_FALSE(o.adaptive.implicit);
  EXPECT_TRUE(o.adaptive.motor_lag);
  EXPECT_EQ(o.adaptive.motor_time_constant_s, 0.03);
  const std::string once = emit_scenario(s);
  EXPECT_NE(once.find("  design: adaptive\n"), std::string::npos);
  EXPECT_NE(once.find("  implicit: false\n"), std::string::npos);
  EXPECT_EQ(emit_scenario(parse_scenario(once, "resolved.yaml")), once);
  // An adaptive key without the design, a bad switch, bounds in the wrong order.
  EXPECT_NE(error_of("observer: {gain_max: 50}\n")
                .find("test.yaml:1:22: observer.gain_max: belongs to design: adaptive"),
            std::string::npos)
      << error_of("observer: {gain_max: 50}\n");
  EXPECT_NE(error_of("observer: {design: adaptive, implicit: maybe}\n")
                .find("observer.implicit: 'maybe' is not true or false"),
            std::string::npos);
  EXPECT_NE(error_of("observer: {design: adaptive, implicit: \"true\"}\n")
                .find("observer.implicit: 'true' is not true or false"),
            std::string::npos);
  EXPECT_NE(error_of("observer: {design: adaptive, gain_min: 9, gain_max: 5}\n")
                .find("observer.gain_max: 5 is below observer.gain_min (9)"),
            std::string::npos)
      << error_of("observer: {design: adaptive, gain_min: 9, gain_max: 5}\n");
  EXPECT_NE(error_of("observer: {design: fancy}\n")
                .find("observer.design: 'fancy' is not one of: paper, adaptive"),
            std::string::npos);
}

TEST(Scenario, AlarmAndFailsafeAreReadWrittenOnlyWhenNotTheDefaultsAndChecked) {
  const std::string plain = emit_scenario(parse_scenario("duration: 5\n", "p.yaml"));
  EXPECT_EQ(plain.find("alarm:"), std::string::npos);
  EXPECT_EQ(plain.find("failsafe:"), std::string::npos);
  const Scenario s = parse_scenario(
      "duration: 5\nalarm: {threshold: 0.08, noise_factor: 6, confirm: 0.2}\n"
      "failsafe: {enabled: false, thrust_margin: 0.8, land_speed: 0.7}\n",
      "a.yaml");
  EXPECT_EQ(s.config.alarm.threshold, 0.08);
  EXPECT_EQ(s.config.alarm.noise_factor, 6.0);
  EXPECT_EQ(s.config.alarm.confirm_s, 0.2);
  EXPECT_FALSE(s.config.failsafe.enabled);
  EXPECT_EQ(s.config.failsafe.thrust_margin, 0.8);
  EXPECT_EQ(s.config.failsafe.land_speed_mps, 0.7);
  const std::string once = emit_scenario(s);
  EXPECT_NE(once.find("alarm:\n  enabled: true\n  threshold: 0.08\n"), std::string::npos) << once;
  EXPECT_NE(once.find("failsafe:\n  enabled: false\n  thrust_margin: 0.8\n"), std::string::npos)
      << once;
  EXPECT_EQ(emit_scenario(parse_scenario(once, "resolved.yaml")), once);
  // Every section written out (campaigns) includes both.
  const std::string all = emit_scenario(parse_scenario("duration: 5\n", "p.yaml"), true);
  EXPECT_NE(all.find("alarm:\n"), std::string::npos);
  EXPECT_NE(all.find("failsafe:\n"), std::string::npos);
  // Bad values name the key and its range; inconsistent ones say why.
  EXPECT_NE(error_of("alarm: {threshold: 0}\n").find("alarm.threshold: 0 is out of range"),
            std::string::npos);
  EXPECT_NE(error_of("alarm: {noise_band: 20}\n").find("alarm.noise_band"), std::string::npos);
  EXPECT_NE(error_of("failsafe: {hover_reserve: 2}\n").find("failsafe.hover_reserve"),
            std::string::npos);
  EXPECT_NE(error_of("failsafe: {max_descent_speed: 0.1}\n").find("failsafe.max_descent_speed"),
            std::string::npos);
  EXPECT_NE(error_of("failsafe: {margin: 1}\n").find("failsafe.margin"), std::string::npos);
}

TEST(Scenario, WindLiftLawGroundAndBatteryAreReadWrittenOnlyWhenSetAndChecked) {
  // Still air and the paper's lift write neither key (the resolved scenario is as before).
  const std::string still = emit_scenario(parse_scenario("duration: 5\n", "p.yaml"));
  EXPECT_EQ(still.find("wind:"), std::string::npos);
  EXPECT_EQ(still.find("\n  lift:"), std::string::npos);
  const Scenario s = parse_scenario(
      "duration: 20\nvehicle: {lift: horizontal}\n"
      "wind: {mean: [2, 0, 0], turbulence: moderate,"
      " gust: {amplitude: 3, direction: [0, 1, 0], start: 5, length: 2}}\n",
      "w.yaml");
  const sim::WindParams& w = s.config.sim.wind;
  EXPECT_EQ(s.config.sim.vehicle.lift, sim::LiftLaw::kHorizontal);
  EXPECT_EQ(w.mean_mps, Vec3(2.0, 0.0, 0.0));
  EXPECT_EQ(w.turbulence.level, sim::TurbulenceLevel::kModerate);
  EXPECT_EQ(w.gust.amplitude_mps, 3.0);
  EXPECT_EQ(w.gust.start_s, 5.0);
  const std::string once = emit_scenario(s);
  EXPECT_NE(once.find("  lift: horizontal\n"), std::string::npos);
  EXPECT_NE(once.find("wind:\n  mean: [2, 0, 0]\n  turbulence: moderate\n  gust:\n"
                      "    amplitude: 3\n"),
            std::string::npos)
      << once;
  EXPECT_EQ(emit_scenario(parse_scenario(once, "resolved.yaml")), once);
  const Scenario e =
      parse_scenario("wind: {turbulence: {sigma: [1, 1, 0.5], length: [20, 20, 3]}}\n", "e.yaml");
  EXPECT_EQ(e.config.sim.wind.turbulence.level, sim::TurbulenceLevel::kExplicit);
  EXPECT_EQ(e.config.sim.wind.turbulence.scales.length_m, Vec3(20.0, 20.0, 3.0));
  const std::string explicit_once = emit_scenario(e);
  EXPECT_NE(explicit_once.find("  turbulence:\n    sigma: [1, 1, 0.5]\n    length: [20, 20, 3]\n"),
            std::string::npos)
      << explicit_once;
  EXPECT_EQ(emit_scenario(parse_scenario(explicit_once, "r.yaml")), explicit_once);
  // Bad wind: a level not in the list, half an explicit turbulence, a length of zero, a gust
  // without a direction or after the flight, a mean out of range, a lift law not in the list.
  EXPECT_NE(error_of("wind: {turbulence: strong}\n")
                .find("wind.turbulence: 'strong' is not one of: none, light, moderate, severe"),
            std::string::npos);
  EXPECT_NE(error_of("wind: {turbulence: {sigma: [1, 1, 1]}}\n").find("needs both sigma"),
            std::string::npos);
  EXPECT_NE(error_of("wind: {turbulence: {sigma: [1, 1, 1], length: [0, 1, 1]}}\n")
                .find("wind.turbulence.length[0]: 0 is out of range"),
            std::string::npos)
      << error_of("wind: {turbulence: {sigma: [1, 1, 1], length: [0, 1, 1]}}\n");
  EXPECT_NE(error_of("wind: {gust: {amplitude: 1, direction: [0, 0, 0]}}\n")
                .find("wind.gust.direction: must not be [0, 0, 0]"),
            std::string::npos);
  EXPECT_NE(error_of("duration: 10\nwind: {gust: {amplitude: 1, start: 12}}\n")
                .find("wind.gust.start: 12 is after the end of the flight"),
            std::string::npos);
  EXPECT_NE(error_of("wind: {mean: [60, 0, 0]}\n").find("wind.mean[0]: 60 is out of range"),
            std::string::npos);
  EXPECT_NE(
      error_of("vehicle: {lift: up}\n").find("vehicle.lift: 'up' is not one of: paper, horizontal"),
      std::string::npos);
  // The ground: written only when not the default, read back, checked.
  EXPECT_EQ(still.find("ground:"), std::string::npos);
  const Scenario g = parse_scenario(
      "ground: {height: -2, max_landing_speed: 0.5, max_landing_tilt_deg: 20}\n", "g.yaml");
  EXPECT_EQ(g.config.sim.ground.height_m, -2.0);
  EXPECT_EQ(g.config.sim.ground.max_landing_speed_mps, 0.5);
  EXPECT_NEAR(g.config.sim.ground.max_landing_tilt_rad, 20.0 * kPi / 180.0, 1e-15);
  const std::string g_once = emit_scenario(g);
  EXPECT_NE(g_once.find("ground:\n  height: -2\n  max_landing_speed: 0.5\n"), std::string::npos)
      << g_once;
  EXPECT_EQ(emit_scenario(parse_scenario(g_once, "r.yaml")), g_once);
  EXPECT_NE(error_of("ground: {max_landing_tilt_deg: 120}\n")
                .find("ground.max_landing_tilt_deg: 120 is out of range"),
            std::string::npos);
  EXPECT_NE(error_of("ground: {contact: false}\n").find("ground.contact: unknown key"),
            std::string::npos);
  // The battery: written only when enabled, read back, checked.
  EXPECT_EQ(still.find("battery:"), std::string::npos);
  const Scenario b = parse_scenario(
      "battery: {enabled: true, cells: 3, capacity: 2200, px4_compensation: true}\n", "b.yaml");
  EXPECT_TRUE(b.config.sim.battery.enabled);
  EXPECT_EQ(b.config.sim.battery.cells, 3);
  EXPECT_TRUE(b.config.sim.battery.px4_compensation);
  const std::string b_once = emit_scenario(b);
  EXPECT_NE(b_once.find("battery:\n  enabled: true\n  cells: 3\n  capacity: 2200\n"),
            std::string::npos)
      << b_once;
  EXPECT_EQ(emit_scenario(parse_scenario(b_once, "r.yaml")), b_once);
  EXPECT_NE(error_of("battery: {cells: 0}\n").find("battery.cells: 0 is out of range"),
            std::string::npos)
      << error_of("battery: {cells: 0}\n");
  EXPECT_NE(
      error_of("battery: {enabled: yes}\n").find("battery.enabled: 'yes' is not true or false"),
      std::string::npos);
}

TEST(Scenario, ShortFlightsClipTheDefaultWindows) {
  const Scenario s = parse_scenario("duration: 20\nfault: {type: additive}\n", "t.yaml");
  EXPECT_DOUBLE_EQ(s.config.fault.profile.t_start_s, 15.0);
  EXPECT_DOUBLE_EQ(s.config.fault.profile.t_end_s, 20.0);
  EXPECT_DOUBLE_EQ(s.config.compensation.t_off_s, 20.0);
  ASSERT_EQ(s.phases.size(), 2u);
  EXPECT_DOUBLE_EQ(s.phases[1].t1, 20.0);
}

struct BadCase {
  const char* yaml;
  const char* expect;  // substring of the message
};

TEST(Scenario, RejectsBadInputNamingFileLineKeyAndRange) {
  const BadCase cases[] = {
      {"durration: 60\n", "test.yaml:1:1: durration: unknown key"},
      {"vehicle:\n  mass: -0.8\n",
       "test.yaml:2:9: vehicle.mass: -0.8 is out of range (allowed [0.001, 1000] kg)"},
      {"vehicle: {mass: heavy}\n", "vehicle.mass: 'heavy' is not a number"},
      {"observer: {alpha: .nan}\n", "observer.alpha: '.nan' is not finite"},
      {"observer: {beta: .inf}\n", "observer.beta: '.inf' is not finite"},
      {"rates: {physics: 1000, controller: 300}\n",
       "rates.controller: 300 Hz does not divide the physics rate 1000 Hz"},
      {"rates: {controller: 0}\n", "rates.controller: 0 is out of range"},
      {"rates: {mocap: 120.5}\n", "rates.mocap: '120.5' is not an integer"},
      {"duration: 20\nphases: [[0, 15], [15, 30]]\n",
       "phases[1]: [15, 30] must satisfy 0 <= t0 < t1 <= duration (20 s)"},
      {"phases: [[10, 5]]\n", "phases[0]"},
      {"fault: {type: explosive}\n",
       "fault.type: 'explosive' is not one of: none, additive, effectiveness"},
      {"fault: {type: effectiveness, magnitude: 1.5}\n",
       "fault.magnitude: 1.5 is out of range (allowed [0, 1])"},
      {"fault: {type: additive, start: 30, end: 20}\n", "fault.end: 20 is before start 30"},
      {"stc: {d1: [0.1, 0.1, 0.05], k1: [1, 1, 1]}\n", "stc.d1: give either d1"},
      {"controller: fuzzy\n",
       "controller: 'fuzzy' is not one of: stc-sto, stc-only, cascaded-pid, inertial-sto"},
      {"controller: {lambda: 4}\n", "controller: must be one of stc-sto"},
      {"stc: {lambda: [4, 4]}\n", "stc.lambda: must be a list of 3 numbers"},
      {"observer: [1, 2]\n", "observer: must be a mapping"},
      {"trajectory: {type: circle, period: 10}\n", "trajectory.period: unknown key"},
      {"motor_faults: [{motor: 5, dk: 0.2}]\n",
       "motor_faults[0].motor: 5 is out of range (allowed [1, 4])"},
      {"vehicle: {mass: 3.0}\n", "vehicle: the four motors (28 N) cannot lift the weight"},
      {"- just\n- a list\n", "(top level): must be a mapping"},
      {"", "the scenario is empty"},
      {"fault: {type: additive\n", "not valid YAML"},
      {"compensation: {on: 10, off: 5}\n", "compensation: off (5) is before on (10)"},
      {"thrust: {hover: 1.2}\n", "thrust.hover: 1.2 is out of range (allowed (0, 1))"},
      // A quoted scalar is a string, wherever it is written: not a number, not an integer.
      {"duration: \"20\"\n", "test.yaml:1:11: duration: must be a number, not a string"},
      {"duration: '20'\n", "test.yaml:1:11: duration: must be a number, not a string"},
      {"vehicle: {inertia: [0.01, \"0.01\", 0.02]}\n",
       "vehicle.inertia[1]: must be a number, not a string"},
      {"seed: \"7\"\n", "seed: must be an integer, not a string"},
      {"rates: {controller: '200'}\n", "rates.controller: must be an integer, not a string"},
      {"duration: 20\nphases: [[0, \"10\"], [10, 20]]\n",
       "phases[0]: must be a number, not a string"},
      {"fault: {type: additive, magnitude: \"0.5\"}\n",
       "fault.magnitude: must be a number, not a string"},
  };
  for (const BadCase& c : cases) {
    const std::string msg = error_of(c.yaml);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "input:\n" << c.yaml << "message: " << msg;
    EXPECT_EQ(msg.rfind("test.yaml", 0), 0u) << msg;  // always starts with the file name
  }
}

TEST(Scenario, QuotedWordsStillChooseTheirOption) {
  // Quotes make a string: fine where a word is expected (a choice, a name).
  const Scenario s =
      parse_scenario("name: \"q\"\nfault: {type: \"additive\", shape: 'gradual'}\n", "test.yaml");
  EXPECT_EQ(s.name, "q");
  EXPECT_EQ(s.config.fault.type, fault::FaultType::kAdditive);
  EXPECT_EQ(s.fault_shape, FaultShape::kGradual);
}

// Regression (found by fuzz/fuzz_scenario): a motor fault whose `motor` key is present
// but empty passed the "needs 'motor'" check, kept motor = 0 and wrote dk[-1] (out of bounds).
TEST(Scenario, MotorFaultWithAnEmptyMotorKeyIsRejected) {
  for (const char* yaml :
       {"motor_faults: [{motor: , dk: 0.3, start: 12, end: 25}]\n",
        "motor_faults: [{motor: ~, dk: 0.3}]\n", "motor_faults:\n  - motor:\n    dk: 0.3\n"}) {
    const std::string msg = error_of(yaml);
    EXPECT_NE(msg.find("motor_faults[0]: needs 'motor' (1 to 4"), std::string::npos) << yaml << msg;
  }
}

TEST(Scenario, MissingAndBinaryFilesAreScenarioErrors) {
  EXPECT_THROW(load_scenario("/nonexistent/dir/x.yaml"), ScenarioError);
  try {
    load_scenario("/nonexistent/dir/x.yaml");
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.yaml: cannot open"),
              std::string::npos);
  }
  EXPECT_THROW(parse_scenario(std::string("a: \x01\x02", 6), "bin"), ScenarioError);
}

}  // namespace
}  // namespace supertwist::experiment

namespace supertwist::experiment {
namespace {

TEST(Scenario, ExtremeValuesAreRefusedInTheUsersWordsBeforeTheFlight) {
  // 1e-300 kg flew into a non-finite state; a gravity of 0 failed under the derived
  // thrust.hover, which the file did not give; a motor lag below the physics step diverged.
  EXPECT_EQ(error_of("vehicle: {mass: 1e-300}\n"),
            "test.yaml:1:17: vehicle.mass: 1e-300 is out of range (allowed [0.001, 1000] kg)");
  EXPECT_EQ(error_of("vehicle: {inertia: [1e-300, 1e-300, 1e-300]}\n"),
            "test.yaml:1:21: vehicle.inertia[0]: 1e-300 is out of range (allowed [1e-08, 1000] kg "
            "m^2)");
  EXPECT_EQ(
      error_of("vehicle: {gravity: 0}\n"),
      "test.yaml:1:10: vehicle: its hover thrust mass * gravity / (4 motor_max_thrust) = 0 is "
      "out of range (allowed (0, 1)) (give thrust.hover, or a vehicle that needs thrust to "
      "hover)");
  EXPECT_EQ(error_of("vehicle: {gravity: 0}\nthrust: {hover: 0.3}\n"), "");
  EXPECT_EQ(error_of("vehicle: {motor_time_constant: 0.0001}\n"),
            "test.yaml:1:32: vehicle.motor_time_constant: 1e-04 s is shorter than a physics step "
            "(0.001 s at rates.physics 1000 Hz; allowed at least that)");
  EXPECT_EQ(error_of("rates: {physics: 10000, inner_loop: 10000}\nvehicle: {motor_time_constant: "
                     "0.0001}\n"),
            "");
  // Rates of 10^6 Hz: the mocap latency buffer is named by the keys a user writes.
  EXPECT_NE(error_of("rates: {physics: 1000000, inner_loop: 1000000, controller: 1000000, mocap: "
                     "1000000}\n")
                .find("sensors.latency: 0.01 s at rates.mocap 1000000 Hz holds too many samples"),
            std::string::npos);
}

TEST(Scenario, PredictIsReadWrittenOnlyWhenOnAndChecked) {
  const Scenario plain = parse_scenario("duration: 5\n", "p.yaml");
  EXPECT_FALSE(plain.config.predict);
  EXPECT_EQ(emit_scenario(plain).find("predict:"), std::string::npos);
  const Scenario s = parse_scenario("duration: 5\npredict: true\n", "a.yaml");
  EXPECT_TRUE(s.config.predict);
  const std::string once = emit_scenario(s);
  EXPECT_NE(once.find("\npredict: true\n"), std::string::npos) << once;
  EXPECT_EQ(emit_scenario(parse_scenario(once, "resolved.yaml")), once);
  EXPECT_NE(emit_scenario(plain, true).find("\npredict: false\n"), std::string::npos);
  try {
    (void)parse_scenario("predict: sometimes\n", "bad.yaml");
    FAIL() << "accepted a non-boolean";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("predict"), std::string::npos) << e.what();
  }
}

TEST(Scenario, SetpointInterfaceAndAttitudeControllerAreReadWrittenOnlyWhenSetAndChecked) {
  // The default (rates, PX4's attitude gains) writes neither key: scenarios emit as before.
  const Scenario plain = parse_scenario("duration: 5\n", "p.yaml");
  EXPECT_EQ(plain.config.setpoint, SetpointInterface::kRates);
  const std::string plain_text = emit_scenario(plain);
  EXPECT_EQ(plain_text.find("setpoint:"), std::string::npos);
  EXPECT_EQ(plain_text.find("attitude_controller:"), std::string::npos);
  EXPECT_EQ(emit_scenario(parse_scenario("duration: 5\nsetpoint: rates\n", "r.yaml")), plain_text);

  const Scenario s = parse_scenario(
      "duration: 5\nsetpoint: attitude\n"
      "attitude_controller: {p: [5, 5.5, 2], yaw_weight: 0.5, rate_max_deg: [100, 130, 50]}\n",
      "a.yaml");
  EXPECT_EQ(s.config.setpoint, SetpointInterface::kAttitude);
  EXPECT_EQ(s.config.sim.attitude.p_gain, Vec3(5.0, 5.5, 2.0));
  EXPECT_EQ(s.config.sim.attitude.yaw_weight, 0.5);
  EXPECT_NEAR(s.config.sim.attitude.rate_max_radps.y(), 130.0 * kPi / 180.0, 1e-15);
  const std::string once = emit_scenario(s);
  EXPECT_NE(once.find("\nsetpoint: attitude\n"), std::string::npos) << once;
  EXPECT_NE(once.find("\nattitude_controller:\n  p: [5, 5.5, 2]\n  yaw_weight: 0.5\n"
                      "  rate_max_deg: [100, 130, 50]\n"),
            std::string::npos)
      << once;
  EXPECT_EQ(emit_scenario(parse_scenario(once, "resolved.yaml")), once);
  // The setpoint alone leaves the gains at PX4's defaults, and writes only itself.
  const std::string only = emit_scenario(parse_scenario("setpoint: attitude\n", "o.yaml"));
  EXPECT_NE(only.find("\nsetpoint: attitude\n"), std::string::npos);
  EXPECT_EQ(only.find("attitude_controller:"), std::string::npos);
  // Every section written out (campaigns) includes both.
  const std::string all = emit_scenario(plain, true);
  EXPECT_NE(all.find("\nsetpoint: rates\n"), std::string::npos);
  EXPECT_NE(all.find("\nattitude_controller:\n  p: [6.5, 6.5, 2.8]\n  yaw_weight: 0.4\n"
                     "  rate_max_deg: [220, 220, 200]\n"),
            std::string::npos)
      << all;
  EXPECT_EQ(emit_scenario(parse_scenario(all, "all.yaml"), true), all);

  // Bad values name the key, the place and what is allowed.
  EXPECT_NE(error_of("setpoint: angles\n")
                .find("test.yaml:1:11: setpoint: 'angles' is not one of: rates, attitude"),
            std::string::npos)
      << error_of("setpoint: angles\n");
  EXPECT_NE(error_of("setpoint: {mode: attitude}\n").find("setpoint: must be rates or attitude"),
            std::string::npos);
  EXPECT_NE(error_of("attitude_controller: {yaw_weight: 2}\n")
                .find("attitude_controller.yaw_weight: 2 is out of range (allowed [0, 1])"),
            std::string::npos)
      << error_of("attitude_controller: {yaw_weight: 2}\n");
  EXPECT_NE(error_of("attitude_controller: {rate_max_deg: [0, 220, 200]}\n")
                .find("attitude_controller.rate_max_deg[0]: 0 is out of range"),
            std::string::npos);
  EXPECT_NE(
      error_of("attitude_controller: {gain: 1}\n").find("attitude_controller.gain: unknown key"),
      std::string::npos);
}

}  // namespace
}  // namespace supertwist::experiment
