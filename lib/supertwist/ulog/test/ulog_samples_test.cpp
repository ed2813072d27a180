// The ULog reader on three real PX4 logs (an old-format bench log, a newer SITL log with tagged
// strings and default parameters, and a SITL flight). The folder comes from the CMake cache
// variable SUPERTWIST_ULOG_DATA; the tests skip when it is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "sample_logs.hpp"
#include "supertwist/ulog/ulog.hpp"

namespace supertwist::ulog {
namespace {

using supertwist::test::sample_log;

std::uint64_t total_data(const Summary& s) {
  std::uint64_t n = 0;
  for (const auto& t : s.topics) {
    n += t.messages;
  }
  return n;
}

TEST(UlogSamples, OldFormatBenchLog) {
  SUPERTWIST_SKIP_WITHOUT_SAMPLE_LOG("sample.ulg");
  const auto s = summarize(sample_log("sample.ulg"));
  EXPECT_FALSE(s.result.truncated);
  EXPECT_EQ(s.result.unknown_messages, 0U);
  EXPECT_EQ(s.header.version, 0);
  EXPECT_EQ(s.header.timestamp, 112500176U);
  EXPECT_EQ(s.result.messages, 65199U);
  EXPECT_EQ(s.result.bytes_read, std::filesystem::file_size(sample_log("sample.ulg")));
  EXPECT_EQ(s.formats.size(), 103U);
  EXPECT_EQ(s.topics.size(), 43U);
  EXPECT_EQ(s.parameters.size(), 499U);
  EXPECT_TRUE(s.default_parameters.empty());
  EXPECT_EQ(s.log_messages.size(), 4U);
  EXPECT_EQ(s.log_messages[0].text, "[sensors] no barometer found on /dev/baro0 (2)");
  EXPECT_EQ(s.dropouts, 4U);
  EXPECT_EQ(s.dropout_ms, 119U);
  ASSERT_NE(s.topic("vehicle_attitude"), nullptr);
  EXPECT_EQ(s.topic("vehicle_attitude")->messages, 6461U);
  EXPECT_EQ(s.topic("sensor_combined")->messages, 17070U);
  EXPECT_EQ(s.topic("actuator_controls_0")->messages, 3269U);
  EXPECT_EQ(s.topic("vehicle_rates_setpoint")->messages, 6448U);
  ASSERT_NE(s.topic("distance_sensor", 2), nullptr);
  EXPECT_EQ(s.topic("distance_sensor", 2)->msg_id, 42);
  ASSERT_NE(s.info("ver_hw"), nullptr);
  EXPECT_EQ(s.info("ver_hw")->value.text(), "AUAV_X21");
  ASSERT_NE(s.parameter("MPC_THR_HOVER"), nullptr);
  EXPECT_FLOAT_EQ(static_cast<float>(s.parameter("MPC_THR_HOVER")->value.number()), 0.5F);
  EXPECT_EQ(s.parameter("SYS_AUTOSTART")->value.number(), 10020.0);
  // The old format's thrust lives in vehicle_rates_setpoint.
  ASSERT_NE(s.formats.find("vehicle_rates_setpoint"), s.formats.end());
  EXPECT_NE(s.formats.at("vehicle_rates_setpoint").find("thrust"), nullptr);
}

TEST(UlogSamples, TaggedStringsAndDefaultParameters) {
  SUPERTWIST_SKIP_WITHOUT_SAMPLE_LOG("sample_logging_tagged_and_default_params.ulg");
  const auto s = summarize(sample_log("sample_logging_tagged_and_default_params.ulg"));
  EXPECT_FALSE(s.result.truncated);
  EXPECT_EQ(s.result.unknown_messages, 0U);
  EXPECT_EQ(s.header.version, 1);
  EXPECT_EQ(s.flags.compat[0], kCompatDefaultParameters);
  EXPECT_FALSE(s.flags.data_appended());
  EXPECT_EQ(s.result.messages, 22399U);
  EXPECT_EQ(s.formats.size(), 107U);
  EXPECT_EQ(s.topics.size(), 170U);
  EXPECT_EQ(s.infos.size(), 11U);
  EXPECT_EQ(s.multi_infos.size(), 113U);
  EXPECT_EQ(s.parameters.size(), 696U);
  EXPECT_EQ(s.default_parameters.size(), 44U);
  EXPECT_EQ(s.syncs, 21U);
  ASSERT_EQ(s.log_messages.size(), 7U);
  int tagged = 0;
  for (const auto& m : s.log_messages) {
    tagged += m.tagged ? 1 : 0;
  }
  EXPECT_EQ(tagged, 3);
  EXPECT_EQ(s.log_messages.back().text, "tagged message test");
  EXPECT_EQ(s.info("ver_hw")->value.text(), "PX4_SITL");
  EXPECT_EQ(s.info("ver_sw_branch")->value.text(), "test");
  EXPECT_EQ(s.topic("sensor_combined")->messages, 2028U);
  EXPECT_EQ(s.topic("vehicle_attitude")->messages, 1730U);
  EXPECT_EQ(s.topic("telemetry_status", 3)->messages, 10U);
  EXPECT_EQ(s.parameter("SYS_AUTOSTART")->value.number(), 10016.0);
  EXPECT_EQ(s.default_parameters[0].name, "BAT1_N_CELLS");
  EXPECT_EQ(s.default_parameters[0].default_types, 1);
}

TEST(UlogSamples, SitlFlightCountsParametersAndHoverThrust) {
  SUPERTWIST_SKIP_WITHOUT_SAMPLE_LOG("sample_px4_events.ulg");
  const auto path = sample_log("sample_px4_events.ulg");
  const auto s = summarize(path);
  EXPECT_FALSE(s.result.truncated);
  EXPECT_EQ(s.result.messages, 30910U);
  EXPECT_EQ(s.result.bytes_read, std::filesystem::file_size(path));
  EXPECT_EQ(s.formats.size(), 105U);
  EXPECT_EQ(s.topics.size(), 84U);
  EXPECT_EQ(s.parameters.size(), 875U);
  EXPECT_EQ(s.default_parameters.size(), 62U);
  EXPECT_EQ(s.multi_infos.size(), 212U);
  EXPECT_EQ(s.log_messages.size(), 18U);
  EXPECT_EQ(s.syncs, 62U);
  EXPECT_EQ(total_data(s), s.result.messages - 1 - s.formats.size() - s.topics.size() -
                               s.infos.size() - s.multi_infos.size() - s.parameters.size() -
                               s.default_parameters.size() - s.log_messages.size() - s.syncs -
                               s.dropouts);
  // The rates the sample's notes give, over its 31 s.
  EXPECT_EQ(s.topic("vehicle_local_position")->messages, 313U);
  EXPECT_EQ(s.topic("vehicle_attitude")->messages, 622U);
  EXPECT_EQ(s.topic("vehicle_angular_velocity")->messages, 1558U);
  EXPECT_EQ(s.topic("vehicle_thrust_setpoint")->messages, 1558U);
  EXPECT_EQ(s.topic("actuator_motors")->messages, 313U);
  EXPECT_EQ(s.topic("hover_thrust_estimate")->messages, 76U);
  EXPECT_EQ(s.parameter("SYS_AUTOSTART")->value.number(), 10017.0);
  EXPECT_FLOAT_EQ(static_cast<float>(s.parameter("MPC_THR_HOVER")->value.number()), 0.5F);
  // esc_status nests eight esc_report, each with its own padding.
  EXPECT_EQ(s.formats.at("esc_status").size, 336U);
  EXPECT_NE(s.formats.at("esc_status").find("esc[7].esc_rpm"), nullptr);

  const std::vector<ColumnRequest> req = {{"hover_thrust_estimate", 0, {"hover_thrust", "valid"}},
                                          {"vehicle_land_detected", 0, {"landed"}},
                                          {"vehicle_thrust_setpoint", 0, {"xyz[2]"}}};
  const auto c = read_columns(path, req);
  const auto& h = c.topics[0];
  ASSERT_TRUE(h.found);
  ASSERT_EQ(h.timestamp.size(), 76U);
  EXPECT_EQ(h.column("hover_thrust").type, BaseType::Float);
  EXPECT_EQ(h.column("valid").type, BaseType::Bool);
  EXPECT_NEAR(static_cast<double>(h.timestamp.front() - s.header.timestamp) * 1e-6, 20.8, 0.05);
  int valid = 0;
  double sum = 0;
  for (std::size_t i = 0; i < h.timestamp.size(); ++i) {
    if (h.column("valid").number(i) != 0) {
      ++valid;
      sum += h.column("hover_thrust").number(i);
      EXPECT_NEAR(h.column("hover_thrust").number(i), 0.49, 0.02);
    }
  }
  EXPECT_EQ(valid, 57);
  EXPECT_NEAR(sum / valid, 0.487, 0.001);
  // Airborne between about 16.7 s and 28.1 s after the log starts.
  const auto& land = c.topics[1];
  ASSERT_EQ(land.timestamp.size(), 39U);
  const auto& landed = std::get<std::vector<bool>>(land.column("landed").data);
  std::size_t first_air = landed.size();
  std::size_t back_down = landed.size();
  for (std::size_t i = 0; i < landed.size(); ++i) {
    if (!landed[i] && first_air == landed.size()) {
      first_air = i;
    }
    if (landed[i] && first_air != landed.size() && back_down == landed.size()) {
      back_down = i;
    }
  }
  ASSERT_LT(back_down, landed.size());
  EXPECT_NEAR(static_cast<double>(land.timestamp[first_air] - s.header.timestamp) * 1e-6, 16.74,
              0.01);
  EXPECT_NEAR(static_cast<double>(land.timestamp[back_down] - s.header.timestamp) * 1e-6, 28.13,
              0.01);
  // Thrust while hovering: normalised, negative is up, close to the hover estimate.
  const auto& thrust = c.topics[2];
  ASSERT_EQ(thrust.timestamp.size(), 1558U);
  double hover_thrust_z = 0;
  int n = 0;
  for (std::size_t i = 0; i < thrust.timestamp.size(); ++i) {
    const double t = static_cast<double>(thrust.timestamp[i] - s.header.timestamp) * 1e-6;
    if (t > 22.0 && t < 26.0) {
      hover_thrust_z += thrust.column("xyz[2]").number(i);
      ++n;
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(hover_thrust_z / n, -0.49, 0.05);
}

TEST(UlogSamples, EverySampleStreamsWithTheVisitor) {
  for (const auto* file :
       {"sample.ulg", "sample_logging_tagged_and_default_params.ulg", "sample_px4_events.ulg"}) {
    SUPERTWIST_SKIP_WITHOUT_SAMPLE_LOG(file);
    struct Count : Visitor {
      std::uint64_t data = 0;
      std::uint64_t leaves = 0;
      void on_data(const DataView& d) override {
        ++data;
        for (const auto& leaf : d.format().leaves) {
          if (leaf.count == 1) {
            (void)d.number(leaf);
            ++leaves;
          }
        }
      }
    } v;
    const auto r = read(sample_log(file), v);
    const auto s = summarize(sample_log(file));
    EXPECT_EQ(v.data, total_data(s)) << file;
    EXPECT_GT(v.leaves, v.data) << file;
    EXPECT_FALSE(r.truncated) << file;
  }
}

TEST(UlogSamples, ACutCopyReadsToItsLastWholeMessage) {
  SUPERTWIST_SKIP_WITHOUT_SAMPLE_LOG("sample_px4_events.ulg");
  const auto path = sample_log("sample_px4_events.ulg");
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes.resize(bytes.size() / 2 + 1);
  std::istringstream cut(bytes);
  const auto s = summarize(cut, "half.ulg");
  EXPECT_TRUE(s.result.truncated);
  EXPECT_NE(s.result.warning.find("half.ulg: truncated at offset"), std::string::npos);
  EXPECT_LT(s.result.bytes_read, bytes.size());
  EXPECT_GT(s.result.bytes_read + 65539, bytes.size());
  EXPECT_GT(s.result.messages, 10000U);
}

}  // namespace
}  // namespace supertwist::ulog
