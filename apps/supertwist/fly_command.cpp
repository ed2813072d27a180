// `supertwist fly`: the scenario's controller flies a PX4 vehicle over MAVLink. The command parses
// the options, turns the scenario into the bridge's Mission (trajectory, controller, fault
// schedule, rate, duration: what a companion computer knows; the scenario's simulated plant is not
// used), installs the signal handlers and, after the flight, composes DIR/summary.json: `run`'s
// fields (experiment::summarize() of the log) with "status" ("completed", "not_flown", "aborted"),
// "complete" (status == completed) and "failure" (why not, or null) from the bridge's outcome, plus
// "fly": events, failsafes, link counters and loop timing; it is written atomically with
// DIR/scenario.yaml. The bridge, its failsafes, the real-time loop and the recorder are library
// code (lib/supertwist/bridge/).
#include <sched.h>
#include <sys/mman.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "supertwist/bridge/mission.hpp"
#include "supertwist/bridge/offboard_runtime.hpp"
#include "supertwist/commands.hpp"
#include "supertwist/experiment/output_lock.hpp"
#include "supertwist/experiment/results_writer.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/experiment/summary.hpp"
#include "supertwist/mavlink/udp_link.hpp"
#include "supertwist/signing_option.hpp"

namespace supertwist::cli {

namespace {

volatile std::sig_atomic_t g_fly_signals = 0;
volatile std::sig_atomic_t g_fly_signal_number = 0;
extern "C" void on_fly_signal(int sig) {
  g_fly_signal_number = sig;
  g_fly_signals = static_cast<std::sig_atomic_t>(g_fly_signals + 1);
}

struct FlyOptions {
  std::string connect = "udp://127.0.0.1:14580";
  std::string bind = "127.0.0.1";
  std::string scenario;
  std::string out;
  std::string geofence;
  std::string signing_key;
  bridge::OffboardBridgeParams bridge;
  int sysid = 245, compid = 191, target_sysid = 1, target_compid = 1;
  int rt_priority = 0;
  int local_port = 0;
  Scalar calibrate_hover_s = std::numeric_limits<Scalar>::quiet_NaN();  ///< NaN: the scenario's
  bool quiet = false;
  bool no_timesync = false;
  bool no_predict = false;
  std::string setpoint;  ///< "rates" or "attitude" overrides the scenario's; empty: the scenario's
};

bridge::GeofenceBox parse_geofence(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t pos = 0;
      v.push_back(std::stod(item, &pos));
      if (pos != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw CLI::ValidationError("--geofence", "'" + item + "' is not a number");
    }
  }
  if (v.size() != 6)
    throw CLI::ValidationError("--geofence", "expected XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX (6 numbers)");
  bridge::GeofenceBox g;
  g.min_W = Vec3(v[0], v[1], v[2]);
  g.max_W = Vec3(v[3], v[4], v[5]);
  if (!(g.min_W.array() < g.max_W.array()).all())
    throw CLI::ValidationError("--geofence", "each MIN must be < MAX");
  return g;
}

/// What the bridge flies of scenario `s`.
bridge::Mission mission_from_scenario(const experiment::Scenario& s) {
  bridge::Mission m;
  m.name = s.name;
  m.trajectory = s.trajectory.make();
  m.controller_kind = s.config.controller_kind;
  m.controller = s.config.controller;
  m.pid = s.config.pid;
  m.fault = s.config.fault;
  m.compensation = s.config.compensation;
  m.alarm = s.config.alarm;
  m.failsafe = s.config.failsafe;
  m.controller_hz = s.config.sim.rates.controller_hz;
  m.duration_s = s.config.duration_s;
  m.attitude_setpoints = s.config.setpoint == experiment::SetpointInterface::kAttitude;
  return m;
}

experiment::FlightStatus flight_status(bridge::MissionStatus s) {
  switch (s) {
    case bridge::MissionStatus::kCompleted:
      return experiment::FlightStatus::kCompleted;
    case bridge::MissionStatus::kAborted:
      return experiment::FlightStatus::kAborted;
    case bridge::MissionStatus::kCrashed:
      return experiment::FlightStatus::kCrashed;
    case bridge::MissionStatus::kNotFlown:
      break;
  }
  return experiment::FlightStatus::kNotFlown;
}

/// summary.json of a flight of scenario `s` (its duration the mission's): summarize() of the log,
/// then the "fly" object.
std::string fly_summary_json(const experiment::Scenario& s, const bridge::FlyRunResult& r,
                             const std::string& connect, bool signed_link) {
  using nlohmann::ordered_json;
  experiment::Summary sum = experiment::summarize(s, r.log);
  sum.status = flight_status(r.outcome.status);
  sum.failure = r.outcome.failure;
  sum.calibration = r.calibration;
  sum.crash.reset();  // fly's crash is what the vehicle's state showed, not the simulator's
  if (r.outcome.status == bridge::MissionStatus::kCrashed) {
    sum.crash = experiment::CrashInfo{r.outcome.touchdown_t_s,     "hard touchdown",
                                      r.outcome.touchdown_z_m,     r.outcome.touchdown_vz_mps,
                                      -r.outcome.touchdown_vz_mps, std::nullopt};
  }
  // The failsafe's touchdown is the one the vehicle's states showed after it triggered.
  if (sum.failsafe && sum.failsafe->triggered_s && r.outcome.ground_contact &&
      r.outcome.touchdown_t_s >= *sum.failsafe->triggered_s) {
    sum.failsafe->touchdown_speed_mps = -r.outcome.touchdown_vz_mps;
  }
  sum.wall_time_s = r.wall_time_s;
  sum.real_time_factor = r.wall_time_s > 0 && !r.log.rows.empty()
                             ? (r.log.rows.back().t + r.period_s) / r.wall_time_s
                             : 0.0;
  ordered_json j = ordered_json::parse(experiment::summary_json(sum, true));
  ordered_json fly;
  fly["connect"] = connect;
  fly["signed"] = signed_link;
  fly["vehicle"] = r.vehicle ? ordered_json(*r.vehicle) : ordered_json(nullptr);
  fly["final_phase"] = bridge::to_string(r.final_phase);
  fly["failed"] = r.exit_status != 0;  // not flown, failsafe, crashed, or stopped without landing
  fly["startup_failed"] = r.failed;
  const bridge::BridgeOutcome& oc = r.outcome;
  fly["touchdown"] = oc.ground_contact
                         ? ordered_json{{"t", oc.touchdown_t_s},
                                        {"z", oc.touchdown_z_m},
                                        {"vz", oc.touchdown_vz_mps},
                                        {"hard", oc.status == bridge::MissionStatus::kCrashed}}
                         : ordered_json(nullptr);
  fly["armed_by_bridge"] = r.armed_by_bridge;
  ordered_json events = ordered_json::array();
  ordered_json failsafes = ordered_json::array();
  for (const bridge::BridgeEvent& e : r.events) {
    ordered_json o;
    o["t"] = std::isnan(e.t) ? ordered_json(nullptr) : ordered_json(e.t);
    o["since_start_s"] = e.since_start_s;
    o["mono_s"] = static_cast<Scalar>(e.mono_ns) * 1e-9;
    o["event"] = bridge::to_string(e.kind);
    o["failsafe"] = bridge::is_failsafe(e.kind);
    o["text"] = e.text;
    if (bridge::is_failsafe(e.kind)) failsafes.push_back(o);
    events.push_back(std::move(o));
  }
  fly["failsafes"] = failsafes;
  fly["events"] = events;
  const bridge::BridgeLinkStats& l = r.link;
  nlohmann::ordered_json link;
  l.for_each([&](const char* name, std::uint64_t v) { link[name] = v; });
  link["before_vehicle"] = l.before_vehicle;
  link["rejected_states"] = l.rejected_states;
  link["states"] = l.states;
  link["setpoints_sent"] = l.setpoints_sent;
  link["heartbeats_sent"] = l.heartbeats_sent;
  link["commands_sent"] = l.commands_sent;
  link["send_errors"] = l.send_errors;
  const bridge::BridgeTimeStats& ts = r.time;
  auto num = [](Scalar v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  auto spread = [&](Scalar p50, Scalar p99, Scalar max) {
    return ordered_json{{"median", num(p50)}, {"p99", num(p99)}, {"max", num(max)}};
  };
  link["time_source"] = bridge::to_string(ts.time_source);
  link["predict"] = ts.predict;
  link["state_age_s"] = spread(ts.use_age_p50_s, ts.use_age_p99_s, ts.use_age_max_s);
  link["arrival_age_s"] = spread(ts.arrival_age_p50_s, ts.arrival_age_p99_s, ts.arrival_age_max_s);
  link["round_trip_s"] = num(ts.rtt_s);
  link["min_round_trip_s"] = num(ts.min_rtt_s);
  link["command_delay_s"] = num(ts.command_delay_s);
  link["clock_offset_s"] = num(ts.clock_offset_s);
  link["clock_drift_ppm"] = num(ts.drift_ppm);
  link["predicted_steps"] = ts.predicted_steps;
  link["duplicate_states"] = ts.duplicate_states;
  link["reordered_states"] = ts.reordered_states;
  link["future_stamps"] = ts.future_stamps;
  ordered_json timesync;
  ts.timesync.for_each([&](const char* name, std::uint64_t v) { timesync[name] = v; });
  link["timesync"] = timesync;
  fly["link"] = link;
  const bridge::LoopTimingStats& t = r.timing;
  fly["loop_timing"] = {{"period_s", t.period_s},
                        {"cycles", t.cycles},
                        {"mean_period_s", t.mean_period_s},
                        {"jitter_p50_us", t.jitter_p50_us},
                        {"jitter_p99_us", t.jitter_p99_us},
                        {"jitter_max_us", t.jitter_max_us},
                        {"lateness_p50_us", t.lateness_p50_us},
                        {"lateness_p99_us", t.lateness_p99_us},
                        {"lateness_max_us", t.lateness_max_us},
                        {"work_p99_us", t.work_p99_us},
                        {"work_max_us", t.work_max_us},
                        {"deadline_misses", t.deadline_misses}};
  j["fly"] = fly;
  return j.dump(2) + "\n";
}

}  // namespace

void register_fly(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<FlyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "fly",
      "Fly a scenario on a PX4 vehicle in OFFBOARD body-rate mode over MAVLink (see README\n"
      "'Flying a PX4 vehicle'). Streams setpoints, asks for OFFBOARD, arms only with --arm,\n"
      "flies the trajectory and the fault schedule, lands at the end, on Ctrl-C and on failsafes.\n"
      "Writes DIR/log.csv (flushed every second), DIR/scenario.yaml and DIR/summary.json\n"
      "(status: completed, not_flown, aborted or crashed, and why).\n"
      "PX4 SITL: --connect udp://127.0.0.1:14580 --local-port 14540; `supertwist sitl`: the\n"
      "defaults. fly listens on loopback only (--bind 127.0.0.1): for a vehicle on another host\n"
      "give --bind 0.0.0.0 (every interface) or the address of the interface it is on. Only the\n"
      "vehicle is heard (its address, locked at its first HEARTBEAT, and --target-sysid/compid);\n"
      "everything else (empty, oversize, malformed datagrams, other addresses and systems) is\n"
      "dropped and counted in summary.json fly.link.\n"
      "Exit status: 0 the mission ran to its end (status completed), or Ctrl-C/SIGTERM stopped\n"
      "it and fly landed the vehicle (status aborted); 1 it was not flown (no vehicle, start-up\n"
      "refused or timed out, Ctrl-C before the start: status not_flown) or a failsafe cut it\n"
      "short (state lost, geofence, vehicle disarmed, the pilot still had the vehicle at the\n"
      "end: status aborted), the state showed a hard touchdown (faster than --hard-touchdown\n"
      "within 0.25 m of the ground: status crashed), or a second Ctrl-C stopped fly at once\n"
      "without landing; 2 bad input (options, scenario file).");
  cmd->add_option("--connect,-c", o->connect,
                  "The vehicle's MAVLink address, udp://HOST:PORT (PX4 SITL's offboard link and "
                  "`supertwist sitl` listen on 14580)")
      ->default_val("udp://127.0.0.1:14580");
  cmd->add_option("--bind", o->bind,
                  "Our local IPv4 address: 127.0.0.1 (loopback, unreachable from other hosts), "
                  "0.0.0.0 (every interface) or one interface's address (a real vehicle)")
      ->default_val("127.0.0.1");
  cmd->add_option("--scenario,-s", o->scenario,
                  "Scenario file (YAML): trajectory, controller, faults, rates")
      ->required();
  cmd->add_option("--out,-o", o->out, "Output directory")->required();
  cmd->add_flag("--arm", o->bridge.arm, "Arm the vehicle (otherwise the pilot arms it)");
  cmd->add_option("--duration", o->bridge.duration_s,
                  "Mission length [s] (default: the scenario's)")
      ->check(CLI::Range(0.1, 1e6));
  cmd->add_option("--calibrate-hover", o->calibrate_hover_s,
                  "Before the mission, hover this long at trajectory(0) and set the hover thrust "
                  "from the observer; more than 30 % off thrust.hover, or still moving: refuse and "
                  "land [s] (0: off; default: the scenario's thrust.calibrate_hover)")
      ->check(CLI::Range(0.0, 120.0));
  cmd->add_option("--state-timeout", o->bridge.state_timeout_s,
                  "A state older than this (from its timestamp, with TIMESYNC; else from its "
                  "arrival) -> hover [s]; also the longest a state is predicted forward")
      ->default_val(0.25)
      ->check(CLI::Range(0.005, 5.0));
  cmd->add_flag("--no-timesync", o->no_timesync,
                "Do not run TIMESYNC with the vehicle: state ages from arrival times, no "
                "prediction");
  cmd->add_option("--setpoint", o->setpoint,
                  "What fly sends, overriding the scenario's `setpoint` key: rates (thrust + body "
                  "rates, the default) or attitude (thrust + attitude, flown by PX4's attitude "
                  "controller)")
      ->check(CLI::IsMember({"rates", "attitude"}));
  cmd->add_flag("--no-predict", o->no_predict,
                "Do not carry the state forward over its age and the command's delay (the "
                "controller uses the state as it arrived)");
  cmd->add_option("--land-after", o->bridge.land_after_s,
                  "Stale state this long after the hover -> land [s]")
      ->default_val(1.0)
      ->check(CLI::Range(0.05, 30.0));
  cmd->add_option("--startup-timeout", o->bridge.startup_timeout_s,
                  "Vehicle found, OFFBOARD confirmed and armed within this [s]")
      ->default_val(15.0)
      ->check(CLI::Range(1.0, 3600.0));
  cmd->add_option("--max-start-distance", o->bridge.max_start_distance_m,
                  "Refuse to start farther than this from trajectory(0) [m]")
      ->default_val(1.0)
      ->check(CLI::Range(0.01, 1000.0));
  cmd->add_option("--geofence", o->geofence,
                  "Box XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX [m, ENU]; outside -> land");
  cmd->add_option("--land-speed", o->bridge.land_speed_mps, "Controlled descent rate [m/s]")
      ->default_val(0.5)
      ->check(CLI::Range(0.05, 3.0));
  cmd->add_option("--ground-z", o->bridge.ground_z_m, "Ground height in the local frame [m, ENU]")
      ->default_val(0.0);
  cmd->add_option("--hard-touchdown", o->bridge.hard_touchdown_mps,
                  "A state within 0.25 m of the ground descending faster than this is a hard "
                  "touchdown: status crashed, exit 1 [m/s] (must exceed --land-speed)")
      ->default_val(1.0)
      ->check(CLI::Range(0.1, 20.0));
  cmd->add_option("--sysid", o->sysid, "Our MAVLink system id")
      ->default_val(245)
      ->check(CLI::Range(1, 255));
  cmd->add_option("--compid", o->compid, "Our MAVLink component id")
      ->default_val(191)
      ->check(CLI::Range(1, 255));
  cmd->add_option("--target-sysid", o->target_sysid, "The vehicle's system id")
      ->default_val(1)
      ->check(CLI::Range(1, 255));
  cmd->add_option("--target-compid", o->target_compid, "The vehicle's component id")
      ->default_val(1)
      ->check(CLI::Range(1, 255));
  cmd->add_option(
         "--local-port", o->local_port,
         "Our UDP port (0: ephemeral). PX4 SITL's offboard link sends to 14540: --local-port "
         "14540; `supertwist sitl` answers any port")
      ->default_val(0)
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--rt-priority", o->rt_priority,
                  "SCHED_FIFO priority of the loop (0: normal scheduling)")
      ->default_val(0)
      ->check(CLI::Range(0, 99));
  cmd->add_option(
         "--signing-key", o->signing_key,
         "MAVLink 2 message signing: a 32-byte key as 64 hexadecimal characters, or a file "
         "holding them (better: a command line is visible to other users). Every frame "
         "sent is signed; unsigned, badly signed and replayed frames are rejected and "
         "counted. The vehicle needs the same key")
      ->type_name("KEY|FILE");
  cmd->add_flag("--quiet,-q", o->quiet,
                "No progress lines (events and failsafes are still printed)");
  cmd->callback([o, &exit_code]() {
    experiment::Scenario s = experiment::load_scenario(o->scenario);
    if (!std::isnan(o->calibrate_hover_s)) {  // the flag overrides thrust.calibrate_hover
      s.config.controller.normalizer.calibrate_hover_s = o->calibrate_hover_s;
      try {
        s.config.validate();
      } catch (const std::invalid_argument& e) {
        throw CLI::ValidationError("--calibrate-hover", e.what());
      }
    }
    bridge::OffboardBridgeParams p = o->bridge;
    p.timesync = !o->no_timesync;
    p.predict = !o->no_predict;
    p.own_sysid = static_cast<std::uint8_t>(o->sysid);
    p.own_compid = static_cast<std::uint8_t>(o->compid);
    p.target_sysid = static_cast<std::uint8_t>(o->target_sysid);
    p.target_compid = static_cast<std::uint8_t>(o->target_compid);
    if (!o->geofence.empty()) p.geofence = parse_geofence(o->geofence);
    p.signing = signing_option(o->signing_key);
    if (!std::isnan(p.duration_s)) {  // phases past the new end are dropped, the last one cut
      std::vector<experiment::Phase> kept;
      for (experiment::Phase ph : s.phases) {
        if (ph.t0 >= p.duration_s) continue;
        ph.t1 = std::min(ph.t1, p.duration_s);
        kept.push_back(ph);
      }
      s.phases = kept;
    }
    std::uint32_t bind_ipv4 = 0;
    try {
      bind_ipv4 = mavlink::parse_ipv4(o->bind);
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError("--bind", e.what());
    }
    if (!(p.hard_touchdown_mps > p.land_speed_mps)) {
      throw CLI::ValidationError("--hard-touchdown", "must be greater than --land-speed");
    }
    const mavlink::UdpAddress remote = mavlink::parse_udp_url(o->connect);
    if (mavlink::is_loopback(bind_ipv4) && !mavlink::is_loopback(remote.ipv4)) {
      throw CLI::ValidationError("--bind", o->bind + " (loopback) cannot reach " +
                                               remote.to_string() +
                                               ": give --bind 0.0.0.0 or the address of the "
                                               "interface the vehicle is on");
    }
    mavlink::UdpPacketIo io(mavlink::UdpLink::connect(
        remote, mavlink::UdpAddress{bind_ipv4, static_cast<std::uint16_t>(o->local_port)}));
    mavlink::MonotonicClock clock;
    bridge::Mission mission = mission_from_scenario(s);
    if (!o->setpoint.empty()) mission.attitude_setpoints = o->setpoint == "attitude";
    bridge::OffboardBridge bridge(mission, p, io, clock);
    if (o->rt_priority > 0) {
      sched_param sp{};
      sp.sched_priority = o->rt_priority;
      if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) std::perror("fly: SCHED_FIFO");
      if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) std::perror("fly: mlockall");
    }
    struct sigaction sa {};
    sa.sa_handler = on_fly_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    if (!o->quiet) {
      std::fprintf(stderr, "[fly] %s -> %s, %d Hz, %s%s%s\n", s.name.c_str(), o->connect.c_str(),
                   s.config.sim.rates.controller_hz,
                   control::controller_kind_name(s.config.controller_kind),
                   p.arm ? ", will arm" : ", pilot arms", p.signing ? ", signed" : "");
    }
    // Every input is valid: from here on fly writes DIR, and no other process may meanwhile.
    const experiment::OutputLock lock = experiment::OutputLock::exclusive(o->out);
    bridge::FlyRunOptions ro;
    ro.out_dir = o->out;
    ro.quiet = o->quiet;
    ro.signals = &g_fly_signals;
    ro.signal_number = &g_fly_signal_number;
    const bridge::FlyRunResult r = bridge::run_offboard_realtime(bridge, ro);
    s.config.duration_s = r.duration_s;
    experiment::write_files_atomically(
        o->out, {{"scenario.yaml", experiment::emit_scenario(s)},
                 {"summary.json", fly_summary_json(s, r, o->connect, p.signing.has_value())}});
    const std::string status = bridge::to_string(r.outcome.status);
    std::string why = r.outcome.failure;
    if (why.empty()) why = r.outcome.stop_note;  // completed, then stopped during the landing
    std::fprintf(stderr, "[fly] %s%s%s; exit %d\n", status.c_str(), why.empty() ? "" : ": ",
                 why.c_str(), r.exit_status);
    std::fprintf(stderr,
                 "[fly] loop %.0f Hz: jitter p50 %.1f us, p99 %.1f us, max %.1f us, %llu "
                 "deadline misses; results in %s/\n",
                 1.0 / r.timing.period_s, r.timing.jitter_p50_us, r.timing.jitter_p99_us,
                 r.timing.jitter_max_us, static_cast<unsigned long long>(r.timing.deadline_misses),
                 o->out.c_str());
    exit_code = r.exit_status;
  });
}

}  // namespace supertwist::cli
