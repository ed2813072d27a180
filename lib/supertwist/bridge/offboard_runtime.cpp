#include "supertwist/bridge/offboard_runtime.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/experiment/summary.hpp"
#include "supertwist/record/log_csv.hpp"
#include "supertwist/record/number_format.hpp"

namespace supertwist::bridge {

using namespace mavlink;  // the MAVLink vocabulary: messages, constants, codec, PacketIo, Clock

namespace ex = supertwist::experiment;

FlightRecorder::FlightRecorder(const std::string& dir) : path_(dir + "/log.csv") {
  ex::ensure_directory(dir);
  std::error_code ec;
  std::filesystem::remove(dir + "/summary.json", ec);  // its presence would mark this run complete
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw ex::OutputError(path_ + ": cannot open (" + std::strerror(errno) + ")");
  buffer_.reserve(1 << 16);
  record::append_log_csv_header(buffer_);
  buffer_ += ",state_age,failsafe,phase,offboard\n";
  if (::write(fd_, buffer_.data(), buffer_.size()) != static_cast<ssize_t>(buffer_.size())) {
    throw ex::OutputError(path_ + ": write failed (" + std::strerror(errno) + ")");
  }
  ::fsync(fd_);
}

FlightRecorder::~FlightRecorder() {
  if (fd_ >= 0) {
    ::fsync(fd_);
    ::close(fd_);
  }
}

void FlightRecorder::append(const record::FlightLog& log, const std::vector<BridgeRowExtra>& extra,
                            bool sync) {
  buffer_.clear();
  const std::size_t n = std::min(log.rows.size(), extra.size());
  for (std::size_t k = written_; k < n; ++k) {
    record::append_log_csv_row(buffer_, log.rows[k]);
    buffer_ += ',';
    record::append_number(buffer_, extra[k].state_age_s);
    buffer_ += ',' + std::to_string(extra[k].failsafe) + ',' + std::to_string(extra[k].phase) +
               ',' + std::to_string(extra[k].offboard) + '\n';
  }
  // Whole lines in one write(): a crash leaves the file ending at a line boundary.
  std::size_t off = 0;
  while (off < buffer_.size()) {
    const ssize_t w = ::write(fd_, buffer_.data() + off, buffer_.size() - off);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw ex::OutputError(path_ + ": write failed (" + std::strerror(errno) + ")");
    off += static_cast<std::size_t>(w);
  }
  written_ = n;
  if (sync) ::fsync(fd_);
}

int fly_exit_status(const BridgeOutcome& o) noexcept {
  if (o.stopped_at_once) return 1;
  if (o.status == ex::FlightStatus::kCompleted) return 0;
  if (o.status == ex::FlightStatus::kAborted && o.stopped_by_user) return 0;
  return 1;
}

namespace {
std::string signal_name(const volatile std::sig_atomic_t* number) {
  if (number == nullptr) return "signal";
  switch (static_cast<int>(*number)) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "signal " + std::to_string(static_cast<int>(*number));
  }
}
}  // namespace

std::string format_event(const BridgeEvent& e) {
  char head[64];
  if (std::isnan(e.t)) {
    std::snprintf(head, sizeof head, "[fly] +%.3fs %s ", e.since_start_s,
                  is_failsafe(e.kind) ? "WARN" : "INFO");
  } else {
    std::snprintf(head, sizeof head, "[fly] t=%.3f %s ", e.t,
                  is_failsafe(e.kind) ? "WARN" : "INFO");
  }
  return std::string(head) + to_string(e.kind) + ": " + e.text;
}

std::string fly_summary_json(const ex::Scenario& s_in, const OffboardBridge& bridge,
                             const LoopTimingStats& timing, const std::string& connect,
                             Scalar wall_time_s) {
  using nlohmann::ordered_json;
  ex::Scenario s = s_in;
  s.config.duration_s = bridge.duration_s();
  ex::Summary sum = ex::summarize(s, bridge.log());
  const BridgeOutcome outcome = bridge.outcome();
  sum.status = outcome.status;
  sum.failure = outcome.failure;
  sum.wall_time_s = wall_time_s;
  sum.real_time_factor =
      wall_time_s > 0 && !bridge.log().rows.empty()
          ? (bridge.log().rows.back().t + static_cast<Scalar>(bridge.period_ns()) * 1e-9) /
                wall_time_s
          : 0.0;
  ordered_json j = ordered_json::parse(ex::summary_json(sum, true));
  ordered_json fly;
  fly["connect"] = connect;
  fly["vehicle"] = bridge.has_vehicle() ? ordered_json(bridge.vehicle_address().to_string())
                                        : ordered_json(nullptr);
  fly["final_phase"] = to_string(bridge.phase());
  fly["failed"] = bridge.failed();
  fly["armed_by_bridge"] = bridge.params().arm;
  ordered_json events = ordered_json::array();
  ordered_json failsafes = ordered_json::array();
  for (const BridgeEvent& e : bridge.events()) {
    ordered_json o;
    o["t"] = std::isnan(e.t) ? ordered_json(nullptr) : ordered_json(e.t);
    o["since_start_s"] = e.since_start_s;
    o["mono_s"] = static_cast<Scalar>(e.mono_ns) * 1e-9;
    o["event"] = to_string(e.kind);
    o["failsafe"] = is_failsafe(e.kind);
    o["text"] = e.text;
    if (is_failsafe(e.kind)) failsafes.push_back(o);
    events.push_back(std::move(o));
  }
  fly["failsafes"] = failsafes;
  fly["events"] = events;
  const BridgeLinkStats l = bridge.link_stats();
  fly["link"] = {{"datagrams", l.datagrams},
                 {"frames", l.frames},
                 {"malformed", l.malformed},
                 {"garbage_bytes", l.garbage_bytes},
                 {"foreign_address", l.foreign_address},
                 {"foreign_system", l.foreign_system},
                 {"before_vehicle", l.before_vehicle},
                 {"rejected_states", l.rejected_states},
                 {"states", l.states},
                 {"setpoints_sent", l.setpoints_sent},
                 {"heartbeats_sent", l.heartbeats_sent},
                 {"commands_sent", l.commands_sent},
                 {"send_errors", l.send_errors}};
  fly["loop_timing"] = {{"period_s", timing.period_s},
                        {"cycles", timing.cycles},
                        {"mean_period_s", timing.mean_period_s},
                        {"jitter_p50_us", timing.jitter_p50_us},
                        {"jitter_p99_us", timing.jitter_p99_us},
                        {"jitter_max_us", timing.jitter_max_us},
                        {"lateness_p50_us", timing.lateness_p50_us},
                        {"lateness_p99_us", timing.lateness_p99_us},
                        {"lateness_max_us", timing.lateness_max_us},
                        {"work_p99_us", timing.work_p99_us},
                        {"work_max_us", timing.work_max_us},
                        {"deadline_misses", timing.deadline_misses}};
  j["fly"] = fly;
  return j.dump(2) + "\n";
}

FlyRunResult run_offboard_realtime(OffboardBridge& bridge, const ex::Scenario& scenario,
                                   const FlyRunOptions& opt) {
  FlightRecorder rec(opt.out_dir);
  // Wake-ups as close to the deadline as the kernel can (the default slack is 50 us).
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  const std::int64_t T = bridge.period_ns();
  LoopTimer timer(
      T, static_cast<std::size_t>((bridge.duration_s() + 120.0) * 1e9 / static_cast<double>(T)));
  const std::int64_t start = monotonic_now_ns();
  std::int64_t deadline = start;
  std::int64_t last_sync = start;
  std::size_t events_printed = 0;
  int signals_seen = 0;
  std::int64_t last_progress = start;
  while (!bridge.finished()) {
    sleep_until_monotonic_ns(deadline);
    const std::int64_t wake = monotonic_now_ns();
    const int sig = opt.signals != nullptr ? static_cast<int>(*opt.signals) : 0;
    if (sig > signals_seen) {
      signals_seen = sig;
      if (sig >= 2) {
        bridge.stop_now(signal_name(opt.signal_number));
        for (; events_printed < bridge.events().size(); ++events_printed) {
          std::fprintf(stderr, "%s\n", format_event(bridge.events()[events_printed]).c_str());
        }
        break;
      }
      bridge.request_land(signal_name(opt.signal_number));
    }
    bridge.step();
    for (; events_printed < bridge.events().size(); ++events_printed) {
      std::fprintf(stderr, "%s\n", format_event(bridge.events()[events_printed]).c_str());
    }
    const std::int64_t end = monotonic_now_ns();
    timer.record(deadline, wake, end);
    if (end - last_sync >= 500'000'000) {  // twice a second: at least once a second on disk
      rec.append(bridge.log(), bridge.log_extra(), true);
      last_sync = end;
    }
    if (!opt.quiet && end - last_progress >= 2'000'000'000 && !bridge.log().rows.empty()) {
      const record::LogRow& r = bridge.log().rows.back();
      std::fprintf(stderr, "[fly] t=%.1f %s z=%.3f ez=%+.3f thrust=%.3f f_loss_hat=%.3f\n", r.t,
                   to_string(bridge.phase()), r.z, r.ez, r.throttle, r.f_loss_hat);
      last_progress = end;
    }
    deadline += T;
    if (monotonic_now_ns() > deadline + T) {  // overran by more than a period: skip, don't burst
      const std::int64_t behind = (monotonic_now_ns() - deadline) / T;
      deadline += behind * T;
    }
  }
  rec.append(bridge.log(), bridge.log_extra(), true);
  FlyRunResult res;
  res.timing = timer.stats();
  res.outcome = bridge.outcome();
  res.exit_status = fly_exit_status(res.outcome);
  const Scalar wall = static_cast<Scalar>(monotonic_now_ns() - start) * 1e-9;
  ex::Scenario s = scenario;
  s.config.duration_s = bridge.duration_s();
  ex::write_files_atomically(
      opt.out_dir, {{"scenario.yaml", ex::emit_scenario(s)},
                    {"summary.json", fly_summary_json(s, bridge, res.timing, opt.connect, wall)}});
  return res;
}

}  // namespace supertwist::bridge
