// A project that links supertwist::learn (find_package(supertwist COMPONENTS learn)): reads a PX4
// log and replays the observer on it; exit 0 when the hover thrust agrees with PX4's estimator.
#include <cmath>
#include <cstdio>

#include "supertwist/learn/replay.hpp"

int main() {
  const supertwist::learn::FlightData d = supertwist::learn::load_ulog(FLIGHT_LOG);
  const supertwist::learn::ReplayResult r = supertwist::learn::replay(d, {});
  std::printf("hover thrust %.4f, PX4 %.4f\n", r.estimate.median, r.px4.median);
  return std::abs(r.estimate.median - r.px4.median) <= 0.01 ? 0 : 1;
}
