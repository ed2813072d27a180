#include "supertwist/learn_input.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "supertwist/experiment/scenario.hpp"

namespace supertwist::cli {

namespace {

bool is_ulog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 7> magic{};
  in.read(magic.data(), magic.size());
  return in.gcount() == 7 && std::string(magic.data(), 7) == std::string("ULog\x01\x12\x35", 7);
}

}  // namespace

FlightInput read_flight(const FlightInputOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(o.log, ec)) {
    throw learn::DataError(o.log + ": " + (fs::exists(o.log, ec) ? "not a file" : "no such file"));
  }
  if (std::ifstream probe(o.log, std::ios::binary); !probe) {
    throw learn::DataError(o.log + ": cannot open (" + std::strerror(errno) + ")");
  }
  FlightInput in;
  const bool ulog = is_ulog(o.log);
  in.scenario = o.scenario;
  if (in.scenario.empty() && !ulog) {
    const fs::path beside = fs::path(o.log).parent_path() / "scenario.yaml";
    if (!fs::exists(beside, ec)) {
      throw learn::DataError(o.log +
                             ": not a ULog, and no scenario.yaml beside it to say what the "
                             "controller assumed (give --scenario)");
    }
    in.scenario = beside.string();
  }
  if (!in.scenario.empty()) {
    const experiment::Scenario s = experiment::load_scenario(in.scenario);
    in.controller = s.config.controller;
    in.rate_hz = s.config.sim.rates.controller_hz;
  } else {
    in.controller.model.aero = {0.0, 0.0};  // an unknown vehicle
  }
  if (ulog) {
    try {
      in.data = learn::load_ulog(o.log, &in.warning);
    } catch (const learn::DataError& e) {
      if (in.warning.empty()) throw;
      throw learn::DataError(std::string(e.what()) + "; the log is cut short: " + in.warning);
    }
  } else {
    const control::VehicleModel& m = in.controller.model;
    const control::ThrustNormalizerParams& n = in.controller.normalizer;
    in.data = learn::load_log_csv(
        o.log, {n.hover_thrust, n.min_thrust, n.max_thrust, m.mass_kg * m.gravity});
  }
  return in;
}

}  // namespace supertwist::cli
