#include "supertwist/bridge/offboard_runtime.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "supertwist/record/log_csv.hpp"
#include "supertwist/record/number_format.hpp"

namespace supertwist::bridge {

using namespace mavlink;  // the MAVLink vocabulary: messages, constants, codec, PacketIo, Clock

FlightRecorder::FlightRecorder(const std::string& dir) : path_(dir + "/log.csv") {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw RecorderError(dir + ": cannot create the output directory (" +
                        (ec ? ec.message() : std::string("not a directory")) + ")");
  }
  std::filesystem::remove(dir + "/summary.json", ec);  // its presence would mark this run complete
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw RecorderError(path_ + ": cannot open (" + std::strerror(errno) + ")");
  buffer_.reserve(1 << 16);
  record::append_log_csv_header(buffer_);
  buffer_ += ",state_age,failsafe,phase,offboard\n";
  if (::write(fd_, buffer_.data(), buffer_.size()) != static_cast<ssize_t>(buffer_.size())) {
    throw RecorderError(path_ + ": write failed (" + std::strerror(errno) + ")");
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
    if (w <= 0) throw RecorderError(path_ + ": write failed (" + std::strerror(errno) + ")");
    off += static_cast<std::size_t>(w);
  }
  written_ = n;
  if (sync) ::fsync(fd_);
}

int fly_exit_status(const BridgeOutcome& o) noexcept {
  if (o.stopped_at_once || o.status == MissionStatus::kCrashed) return 1;
  if (o.status == MissionStatus::kCompleted) return 0;
  if (o.status == MissionStatus::kAborted && o.stopped_by_user) return 0;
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

FlyRunResult flight_result(const OffboardBridge& bridge, const LoopTimingStats& timing,
                           Scalar wall_time_s) {
  FlyRunResult r;
  r.outcome = bridge.outcome();
  r.exit_status = fly_exit_status(r.outcome);
  r.log = bridge.log();
  r.events = bridge.events();
  r.calibration = bridge.calibration();
  r.link = bridge.link_stats();
  r.time = bridge.time_stats();
  r.timing = timing;
  r.wall_time_s = wall_time_s;
  r.period_s = static_cast<Scalar>(bridge.period_ns()) * 1e-9;
  r.duration_s = bridge.duration_s();
  r.final_phase = bridge.phase();
  r.failed = bridge.failed();
  r.armed_by_bridge = bridge.params().arm;
  if (bridge.has_vehicle()) r.vehicle = bridge.vehicle_address().to_string();
  return r;
}

FlyRunResult run_offboard_realtime(OffboardBridge& bridge, const FlyRunOptions& opt) {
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
  const Scalar wall = static_cast<Scalar>(monotonic_now_ns() - start) * 1e-9;
  return flight_result(bridge, timer.stats(), wall);
}

}  // namespace supertwist::bridge
