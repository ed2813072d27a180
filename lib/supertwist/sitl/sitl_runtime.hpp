// `supertwist sitl` without the command line: drives a SitlVehicle in real time (a 1 kHz loop on
// absolute CLOCK_MONOTONIC deadlines; the vehicle advances its physics to the clock each cycle),
// writes its events to stderr and, as JSON lines {"mono_s", "sim_t", "event", "text"} flushed one
// by one, to an events file that tests read. With a link impairment (link_impairment.hpp) the loop
// services it every cycle (delayed datagrams, garbage) and, at exit, writes its counters as a last
// event "link_impairment" (stderr and the events file, with the counters as JSON objects). At exit
// the vehicle's own link counters (SitlLinkStats) are written the same way, as the event "link".
#pragma once

#include <csignal>
#include <string>

#include "supertwist/sitl/link_impairment.hpp"
#include "supertwist/sitl/sitl_vehicle.hpp"

namespace supertwist::sitl {

struct SitlRunOptions {
  std::string events_path;  ///< Empty: no events file.
  bool quiet = false;       ///< No event lines on stderr.
  Scalar max_wall_s = 0.0;  ///< Stop after this long (0: until stopped).
  /// Stop when the first flight has ended (SitlVehicle::flights_ended()).
  bool once = false;
  const volatile std::sig_atomic_t* stop = nullptr;   ///< Non-zero: exit.
  const volatile std::sig_atomic_t* pause = nullptr;  ///< Non-zero: ODOMETRY paused.
  /// The vehicle's PacketIo when it is impaired: serviced every cycle, counters written at exit.
  ImpairedPacketIo* impairment = nullptr;
};

/// Runs until *stop, max_wall_s or (with once) the end of the first flight. Returns 0, or 1 if the
/// events file cannot be written.
int run_sitl_realtime(SitlVehicle& vehicle, const SitlRunOptions& opt);

/// One JSON line for an event (no trailing newline).
std::string sitl_event_json(const SitlEvent& e);

/// The "link" event line: mono_s, sim_t, event, text, then "counters" (SitlLinkStats as a JSON
/// object) and "client" (its address, or null).
std::string link_event_json(const SitlVehicle& vehicle, std::int64_t mono_ns);

/// The "link_impairment" event line: mono_s, sim_t, event, text, then "outgoing", "incoming" (or
/// null) and "garbage" counter objects (no trailing newline).
std::string impairment_event_json(const ImpairedPacketIo& io, std::int64_t mono_ns, Scalar sim_t);

}  // namespace supertwist::sitl
