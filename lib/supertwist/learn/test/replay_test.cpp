// The observer replayed on recorded flights: synthetic flights with a known hover thrust, the
// rule that a sample is used only once it has arrived, log.csv reading, the shipped PX4 flight
// (examples/logs) and the other PX4 sample logs (SUPERTWIST_ULOG_DATA; skipped when absent).
#include "supertwist/learn/replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sample_logs.hpp"
#include "supertwist/control/thrust_normalizer.hpp"
#include "ulog_builder.hpp"

namespace supertwist::learn {
namespace {

using supertwist::test::sample_log;

/// A level hover at rest for `seconds`, every signal at `hz`, published `delay` after it was
/// measured, with the normalised thrust `u` that really holds the vehicle.
FlightData hover(Scalar u, Scalar seconds, Scalar hz = 50.0, Scalar delay = 0.0) {
  FlightData d;
  d.source = "synthetic";
  d.format = "test";
  for (Scalar t = 0.0; t <= seconds; t += 1.0 / hz) {
    d.position_W.push(t + delay, t, {0.0, 0.0, 1.5});
    d.velocity_W.push(t + delay, t, Vec3::Zero());
    d.euler.push(t + delay, t, Vec3::Zero());
    d.omega_B.push(t + delay, t, Vec3::Zero());
    d.thrust.push(t, t, u);
  }
  d.end_s = seconds + delay;
  d.airborne.push_back({0.0, seconds, false});  // already flying when the log starts
  return d;
}

TEST(Replay, FindsTheHoverThrustOfMotorsWeakerThanConfigured) {
  // The normaliser believes 0.2803; the vehicle needs 0.3504 (motors 20 % weaker).
  FlightData d = hover(0.3504, 10.0);
  d.configured_hover = 0.2803;
  d.configured_hover_from = "thrust.hover";
  for (const auto design : {control::ObserverDesign::kPaper, control::ObserverDesign::kAdaptive}) {
    ReplayOptions o;
    o.model.aero = {0.0, 0.0};
    o.observer.design = design;
    const ReplayResult r = replay(d, o);
    EXPECT_NEAR(r.estimate.median, 0.3504, 2e-4) << static_cast<int>(design);
    EXPECT_EQ(r.px4.n, 0U);
    // The window starts settle_s after takeoff and ends before_landing_s before touchdown.
    ASSERT_EQ(r.window.size(), 1U);
    EXPECT_NEAR(r.window[0].start_s, 1.0, 1e-9);
    EXPECT_NEAR(r.window[0].end_s, 9.0, 1e-9);
    EXPECT_NEAR(r.window_s, 8.0, 0.01);
  }
}

TEST(Replay, LeavesAnInjectedFaultOutOfTheWindow) {
  FlightData d = hover(0.3504, 10.0);
  d.configured_hover = 0.2803;
  d.injected_fault.push_back({2.0, 5.0, false});
  ReplayOptions o;
  const ReplayResult r = replay(d, o);
  ASSERT_EQ(r.window.size(), 2U);
  EXPECT_NEAR(r.window[0].start_s, 1.0, 1e-9);
  EXPECT_LT(r.window[0].end_s, 2.0);
  EXPECT_GT(r.window[1].start_s, 5.0);
  EXPECT_NEAR(r.window_s, 5.0, 0.02);  // [1, 9] without [2, 5]
}

TEST(Replay, TheMassCancels) {
  // The gains act in newtons, so a heavier vehicle converges more slowly: a longer hover.
  FlightData d = hover(0.45, 30.0);
  d.configured_hover = 0.5;
  ReplayOptions light, heavy;
  light.model.mass_kg = 0.5;
  heavy.model.mass_kg = 5.0;
  light.model.aero = heavy.model.aero = {0.0, 0.0};
  light.settle_s = heavy.settle_s = 15.0;
  const Scalar a = replay(d, light).estimate.median;
  const Scalar b = replay(d, heavy).estimate.median;
  EXPECT_NEAR(a, 0.45, 2e-4);
  EXPECT_NEAR(b, 0.45, 2e-4);
}

TEST(Replay, UsesASampleOnlyOnceItHasArrivedAndKnowsItsAge) {
  // Every state sample is published 40 ms after it was measured.
  FlightData d = hover(0.5, 5.0, 20.0, 0.04);
  d.configured_hover = 0.5;
  ReplayOptions o;
  const ReplayResult r = replay(d, o);
  ASSERT_FALSE(r.rows.empty());
  // The first step with every signal is the first arrival of the state, 40 ms after takeoff.
  EXPECT_NEAR(r.rows.front().t, 0.04, 1e-9);
  std::size_t fresh = 0;
  for (const ReplayRow& row : r.rows) {
    // The state in use was measured at least 40 ms earlier and at most 40 ms + one period.
    EXPECT_GE(row.age_s, 0.04 - 1e-9);
    EXPECT_LE(row.age_s, 0.04 + 0.05 + 1e-9);
    fresh += row.fresh ? 1 : 0;
  }
  // 200 Hz steps on 20 Hz samples: one step in ten sees a new sample.
  EXPECT_NEAR(static_cast<double>(fresh) / static_cast<double>(r.rows.size()), 0.1, 0.01);
}

TEST(Replay, RefusesWhatItCannotReplay) {
  FlightData d = hover(0.5, 5.0);
  ReplayOptions o;
  // No configured hover thrust and none given.
  EXPECT_THROW(replay(d, o), DataError);
  o.hover_thrust = 0.5;
  EXPECT_NO_THROW(replay(d, o));
  // A flight too short for the window.
  FlightData shortd = hover(0.5, 1.5);
  try {
    (void)replay(shortd, o);
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("no near-hover flight"), std::string::npos) << e.what();
  }
  // Timestamps gone wrong: a day in the air.
  FlightData day = hover(0.5, 5.0);
  day.airborne[0].end_s = 86400.0;
  try {
    (void)replay(day, o);
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("24 h airborne, more than the 4 h"), std::string::npos)
        << e.what();
  }
  o.rate_hz = 1.0;
  EXPECT_THROW(replay(d, o), std::invalid_argument);
}

TEST(Replay, WritesItsColumnsAndAFragment) {
  FlightData d = hover(0.3504, 8.0);
  d.configured_hover = 0.2803;
  d.configured_hover_from = "thrust.hover";
  ReplayOptions o;
  o.model.aero = {0.0, 0.0};
  const ReplayResult r = replay(d, o);
  const std::string csv = replay_log_csv(r);
  const std::string head = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(head.rfind("t,flight,fresh,age,", 0), 0U) << head;
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), r.rows.size() + 1);
  const std::string frag = calibration_fragment(r);
  EXPECT_NE(frag.find("thrust:\n  hover: 0.3504\n"), std::string::npos) << frag;
  const std::string json = replay_summary_json(r);
  EXPECT_NE(json.find("\"px4\": null"), std::string::npos) << json;
}

TEST(LogCsv, ReadsTheFlownStateAndNormalisesTheCommandedThrust) {
  const auto dir = std::filesystem::temp_directory_path() / "supertwist_learn_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "log.csv").string();
  {
    std::ofstream f(path);
    f << "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,f_th,throttle\n"
         "0,0,0,1.5,0,0,0.1,0,0,0,0,0,0,7.848,0.28\n"
         "0.005,0,0,1.5,0,0,0.1,0,0,0,0,0,0,15.696,0.56\n";
  }
  const FlightData d = load_log_csv(path, {0.2803, 0.02, 0.95, 7.848});
  ASSERT_EQ(d.thrust.size(), 2U);
  EXPECT_NEAR(d.thrust.value[0], 0.2803, 1e-12);
  EXPECT_NEAR(d.thrust.value[1], 0.5606, 1e-12);
  EXPECT_NEAR(d.velocity_W.value[1].z(), 0.1, 1e-12);
  ASSERT_EQ(d.airborne.size(), 1U);
  EXPECT_DOUBLE_EQ(d.airborne[0].end_s, 0.005);
  {
    std::ofstream f(path);
    f << "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r\n0,0,0,0,0,0,0,0,0,0,0,0,0\n";
  }
  try {
    (void)load_log_csv(path, {0.2803, 0.02, 0.95, 7.848});
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("no column f_th"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(path);
    f << "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,f_th\n0,0,0,0,0,0,0,0,0,0,0,0,0,7\n0,0,0,1\n";
  }
  try {
    (void)load_log_csv(path, {0.2803, 0.02, 0.95, 7.848});
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("log.csv:3: 4 values"), std::string::npos) << e.what();
  }
  {  // fly's log: airborne only in the mission phase (4); state_age dates the state
    std::ofstream f(path);
    f << "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,f_th,state_age,failsafe,phase,offboard\n";
    const int phases[] = {3, 4, 4, 4, 5, 4};
    for (int i = 0; i < 6; ++i) {
      f << 0.005 * i << ",0,0,1.5,0,0,0,0,0,0,0,0,0,7.848,0.02,0," << phases[i] << ",1\n";
    }
  }
  const FlightData fly = load_log_csv(path, {0.2803, 0.02, 0.95, 7.848});
  ASSERT_EQ(fly.airborne.size(), 2U);
  EXPECT_DOUBLE_EQ(fly.airborne[0].start_s, 0.005);
  EXPECT_DOUBLE_EQ(fly.airborne[0].end_s, 0.015);
  EXPECT_DOUBLE_EQ(fly.airborne[1].start_s, 0.025);
  EXPECT_NEAR(fly.velocity_W.sample_s[3], 0.015 - 0.02, 1e-12);
  std::filesystem::remove_all(dir);
}

/// A ULog of a vehicle hovering at 1.5 m for 1 s, airborne from the start, every topic `replay`
/// needs at 10 Hz; `landed` is the declaration of vehicle_land_detected's field.
std::string ulog_hover(const std::string& landed) {
  using supertwist::test::bytes_of;
  using supertwist::test::u64;
  using supertwist::test::u8;
  supertwist::test::LogBuilder log(1, 1'000'000);
  log.flags(0, 0);
  log.format(
      "vehicle_local_position:uint64_t timestamp;float x;float y;float z;float vx;float vy;"
      "float vz;");
  log.format("vehicle_attitude:uint64_t timestamp;float[4] q;");
  log.format("vehicle_angular_velocity:uint64_t timestamp;float[3] xyz;");
  log.format("vehicle_thrust_setpoint:uint64_t timestamp;float[3] xyz;");
  log.format("vehicle_land_detected:uint64_t timestamp;" + landed + ";");
  const char* topics[] = {"vehicle_local_position", "vehicle_attitude", "vehicle_angular_velocity",
                          "vehicle_thrust_setpoint", "vehicle_land_detected"};
  for (std::uint16_t id = 0; id < 5; ++id) log.add(0, id, topics[id]);
  auto floats = [](std::initializer_list<float> v) {
    std::string out;
    for (const float x : v) out += bytes_of(x);
    return out;
  };
  log.data(4, u64(1'000'000) + u8(0));
  for (int k = 0; k <= 10; ++k) {
    const std::uint64_t t = 1'000'000 + 100'000 * static_cast<std::uint64_t>(k);
    log.data(0, u64(t) + floats({0.0F, 0.0F, -1.5F, 0.0F, 0.0F, 0.0F}));
    log.data(1, u64(t) + floats({1.0F, 0.0F, 0.0F, 0.0F}));
    log.data(2, u64(t) + floats({0.0F, 0.0F, 0.0F}));
    log.data(3, u64(t) + floats({0.0F, 0.0F, -0.45F}));
  }
  return log.bytes;
}

TEST(ReplayUlog, AFieldDeclaredAsTextIsRefusedNamingIt) {
  {
    std::istringstream in(ulog_hover("bool landed"));
    const FlightData d = load_ulog(in, "hover.ulg");
    ASSERT_EQ(d.airborne.size(), 1U);
    EXPECT_EQ(d.thrust.size(), 11U);
    EXPECT_NEAR(d.thrust.value[0], 0.45, 1e-6);
  }
  // A log may declare any type under a known name: a char field is refused, not read as a number.
  std::istringstream in(ulog_hover("char landed"));
  try {
    (void)load_ulog(in, "hover.ulg");
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), "hover.ulg: vehicle_land_detected.landed is text (char), not a number");
  }
}

TEST(ReplaySamples, PX4FlightHoverThrustAgreesWithPX4sEstimator) {
  // The shipped flight (examples/logs), the SITL flight of the sample logs.
  std::string warning;
  const FlightData d = load_ulog(SUPERTWIST_FLIGHT_LOG, &warning);
  EXPECT_TRUE(warning.empty()) << warning;
  ASSERT_TRUE(d.configured_hover.has_value());
  EXPECT_DOUBLE_EQ(*d.configured_hover, 0.5);
  ASSERT_EQ(d.airborne.size(), 1U);
  EXPECT_NEAR(d.airborne[0].start_s, 16.74, 0.01);
  EXPECT_NEAR(d.airborne[0].end_s, 28.13, 0.01);
  EXPECT_EQ(d.px4_hover.size(), 57U);
  for (const auto design : {control::ObserverDesign::kPaper, control::ObserverDesign::kAdaptive}) {
    ReplayOptions o;
    o.model.aero = {0.0, 0.0};
    o.observer.design = design;
    const ReplayResult r = replay(d, o);
    ASSERT_GT(r.px4.n, 0U);
    EXPECT_GT(r.window_s, 2.5);  // the steady descent: this flight hardly hovers
    EXPECT_NEAR(r.px4.median, 0.487, 0.01);
    EXPECT_NEAR(r.estimate.median, r.px4.median, 0.01) << static_cast<int>(design);
  }
}

TEST(ReplaySamples, LogsWithoutAFlightAreRefusedNamingWhatIsMissing) {
  SUPERTWIST_SKIP_WITHOUT_SAMPLE_LOG("sample.ulg");
  auto message = [](const std::string& file) -> std::string {
    try {
      (void)load_ulog(sample_log(file));
    } catch (const DataError& e) {
      return e.what();
    }
    return "";
  };
  const std::string bench = message("sample.ulg");
  EXPECT_NE(bench.find("no landing state"), std::string::npos) << bench;
  EXPECT_NE(bench.find("vehicle_land_detected"), std::string::npos) << bench;
  const std::string ground = message("sample_logging_tagged_and_default_params.ulg");
  EXPECT_NE(ground.find("no multicopter flight"), std::string::npos) << ground;
  EXPECT_NE(ground.find("airborne"), std::string::npos) << ground;
}

}  // namespace
}  // namespace supertwist::learn
