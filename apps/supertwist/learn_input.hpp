// Reading a recorded flight for `replay`, `calibrate` and `identify`: a PX4 ULog (recognised by
// its magic bytes) or a log.csv of `supertwist run` / `fly`, with the scenario that says what the
// controller assumed (a log.csv's own DIR/scenario.yaml unless --scenario names one).
#pragma once

#include <string>

#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/learn/flight_data.hpp"

namespace supertwist::cli {

struct FlightInputOptions {
  std::string log;
  std::string scenario;  ///< empty: a log.csv's DIR/scenario.yaml; a ULog: none
};

struct FlightInput {
  learn::FlightData data;
  /// The controller's side of the scenario: model (a ULog without a scenario: the default mass
  /// and gravity, no drag and no lift -- the vehicle is unknown), observer, normaliser.
  control::FaultTolerantControllerParams controller;
  double rate_hz = 200.0;  ///< the scenario's controller rate
  std::string scenario;    ///< the scenario file read (empty: none)
  std::string warning;     ///< a truncated ULog's warning (empty otherwise)
};

/// Reads the flight; throws learn::DataError (unusable log), ulog::ParseError (malformed ULog)
/// or experiment::ScenarioError (bad scenario), each naming the file.
FlightInput read_flight(const FlightInputOptions& o);

}  // namespace supertwist::cli
