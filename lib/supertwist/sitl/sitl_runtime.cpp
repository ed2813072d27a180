#include "supertwist/sitl/sitl_runtime.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace supertwist::sitl {

using namespace mavlink;  // the MAVLink vocabulary: messages, constants, codec, PacketIo, Clock

std::string sitl_event_json(const SitlEvent& e) {
  nlohmann::ordered_json j;
  j["mono_s"] = static_cast<double>(e.mono_ns) * 1e-9;
  j["sim_t"] = e.sim_t;
  j["event"] = e.name;
  j["text"] = e.text;
  return j.dump();
}

namespace {

nlohmann::ordered_json stats_json(const ImpairmentStats& s) {
  return {{"offered", s.offered},   {"dropped", s.dropped},     {"duplicated", s.duplicated},
          {"delayed", s.delayed},   {"reordered", s.reordered}, {"overflow", s.overflow},
          {"oversize", s.oversize}, {"released", s.released},   {"max_queued", s.max_queued}};
}

}  // namespace

std::string impairment_event_json(const ImpairedPacketIo& io, std::int64_t mono_ns, Scalar sim_t) {
  const ImpairmentStats& o = io.outgoing().stats();
  const ImpairmentStats& g = io.garbage_stats();
  char text[256];
  std::snprintf(
      text, sizeof text,
      "out: %llu offered, %llu dropped, %llu duplicated, %llu delayed, %llu reordered, "
      "%llu overflow; garbage: %llu sent",
      static_cast<unsigned long long>(o.offered), static_cast<unsigned long long>(o.dropped),
      static_cast<unsigned long long>(o.duplicated), static_cast<unsigned long long>(o.delayed),
      static_cast<unsigned long long>(o.reordered), static_cast<unsigned long long>(o.overflow),
      static_cast<unsigned long long>(g.garbage_sent));
  nlohmann::ordered_json j;
  j["mono_s"] = static_cast<double>(mono_ns) * 1e-9;
  j["sim_t"] = sim_t;
  j["event"] = "link_impairment";
  j["text"] = text;
  j["outgoing"] = stats_json(o);
  j["incoming"] = io.incoming() != nullptr ? stats_json(io.incoming()->stats())
                                           : nlohmann::ordered_json(nullptr);
  j["garbage"] = {
      {"sent", g.garbage_sent}, {"bytes", g.garbage_bytes}, {"skipped", g.garbage_skipped}};
  j["send_failures"] = io.send_failures();
  return j.dump();
}

std::string link_event_json(const SitlVehicle& vehicle, std::int64_t mono_ns) {
  const SitlLinkStats l = vehicle.link_stats();
  char text[384];
  std::snprintf(text, sizeof text,
                "%llu datagrams: %llu frames, %llu empty, %llu oversize, %llu without a frame, "
                "%llu from other addresses, %llu from other systems, %llu commands rejected; "
                "signing: %llu unsigned, %llu bad signatures, %llu replayed",
                static_cast<unsigned long long>(l.datagrams),
                static_cast<unsigned long long>(l.frames), static_cast<unsigned long long>(l.empty),
                static_cast<unsigned long long>(l.oversize),
                static_cast<unsigned long long>(l.no_frame),
                static_cast<unsigned long long>(l.foreign_address),
                static_cast<unsigned long long>(l.foreign_system),
                static_cast<unsigned long long>(l.rejected_commands),
                static_cast<unsigned long long>(l.unsigned_frames),
                static_cast<unsigned long long>(l.bad_signature),
                static_cast<unsigned long long>(l.replayed));
  nlohmann::ordered_json j;
  j["mono_s"] = static_cast<double>(mono_ns) * 1e-9;
  j["sim_t"] = vehicle.flying() || vehicle.touched_down() ? vehicle.simulator().time() : 0.0;
  j["event"] = "link";
  j["text"] = text;
  nlohmann::ordered_json counters;
  l.for_each([&](const char* name, std::uint64_t v) { counters[name] = v; });
  counters["before_client"] = l.before_client;
  counters["rejected_commands"] = l.rejected_commands;
  counters["clients"] = l.clients;
  counters["gcs_commands"] = l.gcs_commands;
  j["counters"] = counters;
  j["client"] = vehicle.has_client() ? nlohmann::ordered_json(vehicle.client_address().to_string())
                                     : nlohmann::ordered_json(nullptr);
  const mavlink::TimeSync& ts = vehicle.timesync();
  auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  nlohmann::ordered_json timesync = {
      {"synced", ts.synced()},
      {"client_offset_s", ts.synced() ? finite(static_cast<double>(ts.offset_ns()) * 1e-9)
                                      : nlohmann::ordered_json(nullptr)},
      {"rtt_s", finite(ts.rtt_s())}};
  ts.stats().for_each([&](const char* name, std::uint64_t v) { timesync[name] = v; });
  j["timesync"] = timesync;
  j["odometry_send_age_s"] = {{"median", finite(vehicle.odometry_send_age_s(0.5))},
                              {"p99", finite(vehicle.odometry_send_age_s(0.99))},
                              {"max", finite(vehicle.odometry_send_age_max_s())}};
  return j.dump();
}

int run_sitl_realtime(SitlVehicle& vehicle, const SitlRunOptions& opt) {
  std::FILE* events = nullptr;
  if (!opt.events_path.empty()) {
    events = std::fopen(opt.events_path.c_str(), "w");
    if (events == nullptr) {
      std::fprintf(stderr, "sitl: cannot write %s\n", opt.events_path.c_str());
      return 1;
    }
  }
  constexpr std::int64_t kPeriod = 1'000'000;  // 1 kHz
  const std::int64_t start = monotonic_now_ns();
  std::int64_t deadline = start;
  std::size_t printed = 0;
  while (opt.stop == nullptr || *opt.stop == 0) {
    sleep_until_monotonic_ns(deadline, opt.stop);
    if (opt.pause != nullptr) vehicle.set_stream_paused(*opt.pause != 0);
    vehicle.step();
    if (opt.impairment != nullptr) opt.impairment->service();
    for (; printed < vehicle.events().size(); ++printed) {
      const SitlEvent& e = vehicle.events()[printed];
      if (!opt.quiet)
        std::fprintf(stderr, "[sitl] t=%.3f %s: %s\n", e.sim_t, e.name.c_str(), e.text.c_str());
      if (events != nullptr) {
        std::fprintf(events, "%s\n", sitl_event_json(e).c_str());
        std::fflush(events);
      }
    }
    if (opt.once && vehicle.flights_ended() >= 1) {
      if (!opt.quiet) std::fprintf(stderr, "[sitl] --once: the flight has ended, exiting\n");
      break;
    }
    if (opt.max_wall_s > 0 &&
        static_cast<double>(monotonic_now_ns() - start) * 1e-9 > opt.max_wall_s)
      break;
    deadline += kPeriod;
    const std::int64_t now = monotonic_now_ns();
    if (now > deadline + kPeriod) deadline += (now - deadline) / kPeriod * kPeriod;
  }
  {
    const std::string line = link_event_json(vehicle, monotonic_now_ns());
    if (!opt.quiet) std::fprintf(stderr, "[sitl] %s\n", line.c_str());
    if (events != nullptr) {
      std::fprintf(events, "%s\n", line.c_str());
      std::fflush(events);
    }
  }
  if (opt.impairment != nullptr) {
    const std::string line = impairment_event_json(
        *opt.impairment, monotonic_now_ns(),
        vehicle.flying() || vehicle.touched_down() ? vehicle.simulator().time() : 0.0);
    if (!opt.quiet) std::fprintf(stderr, "[sitl] %s\n", line.c_str());
    if (events != nullptr) {
      std::fprintf(events, "%s\n", line.c_str());
      std::fflush(events);
    }
  }
  if (events != nullptr) std::fclose(events);
  return 0;
}

}  // namespace supertwist::sitl
