#include "supertwist/mavlink/sitl_runtime.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

namespace supertwist::mavlink {

std::string sitl_event_json(const SitlEvent& e) {
  nlohmann::ordered_json j;
  j["mono_s"] = static_cast<double>(e.mono_ns) * 1e-9;
  j["sim_t"] = e.sim_t;
  j["event"] = e.name;
  j["text"] = e.text;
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
    for (; printed < vehicle.events().size(); ++printed) {
      const SitlEvent& e = vehicle.events()[printed];
      if (!opt.quiet)
        std::fprintf(stderr, "[sitl] t=%.3f %s: %s\n", e.sim_t, e.name.c_str(), e.text.c_str());
      if (events != nullptr) {
        std::fprintf(events, "%s\n", sitl_event_json(e).c_str());
        std::fflush(events);
      }
    }
    if (opt.max_wall_s > 0 &&
        static_cast<double>(monotonic_now_ns() - start) * 1e-9 > opt.max_wall_s)
      break;
    deadline += kPeriod;
    const std::int64_t now = monotonic_now_ns();
    if (now > deadline + kPeriod) deadline += (now - deadline) / kPeriod * kPeriod;
  }
  if (events != nullptr) std::fclose(events);
  return 0;
}

}  // namespace supertwist::mavlink
