// `supertwist sitl`: the simulator as a PX4-like MAVLink vehicle. The CLI parses
// options and maps signals: SIGINT/SIGTERM stop, SIGUSR1 pauses the ODOMETRY stream, SIGUSR2
// resumes it. The vehicle and its loop are library code (lib/supertwist/mavlink/sitl_*.hpp); the
// link impairment options (--drop ... --garbage-rate) put a LinkImpairment (link_impairment.hpp)
// between the vehicle and its socket.
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include "supertwist/commands.hpp"
#include "supertwist/experiment/closed_loop.hpp"
#include "supertwist/experiment/scenario.hpp"
#include "supertwist/mavlink/udp_link.hpp"
#include "supertwist/signing_option.hpp"
#include "supertwist/sitl/link_impairment.hpp"
#include "supertwist/sitl/sitl_runtime.hpp"

namespace supertwist::cli {

namespace {

volatile std::sig_atomic_t g_sitl_stop = 0;
volatile std::sig_atomic_t g_sitl_pause = 0;
extern "C" void on_sitl_stop(int) { g_sitl_stop = 1; }
extern "C" void on_sitl_pause(int) { g_sitl_pause = 1; }
extern "C" void on_sitl_resume(int) { g_sitl_pause = 0; }

struct SitlOptions {
  std::string listen = "udp://127.0.0.1:14580";
  std::string scenario;
  std::string events;
  std::string signing_key;
  std::string odometry_frame = "body";
  sitl::SitlParams p;
  sitl::ImpairmentParams impair;
  bool impair_incoming = false;
  bool no_timesync = false;
  double max_time = 0.0;
  bool once = false;
  bool quiet = false;
};

/// What the vehicle simulates of scenario `s`: its simulator (vehicle, aerodynamics, inner loop,
/// sensors, rates), start, seed and motor faults, and its controller as the autopilot. The command
/// fault (`fault:`) is the bridge's.
sitl::SitlVehicleConfig vehicle_from_scenario(const experiment::Scenario& s) {
  sitl::SitlVehicleConfig v;
  v.sim = s.config.sim;
  const auto traj = s.trajectory.make();
  v.initial = experiment::ClosedLoop(s.config, *traj).initial_state();  // the same start as `run`
  v.seed = s.config.seed;
  v.motor_faults = s.config.motor_faults;
  v.autopilot = s.config.controller;
  return v;
}

}  // namespace

void register_sitl(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SitlOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sitl",
      "Run the simulator as a PX4-like MAVLink vehicle for `supertwist fly` (or any offboard\n"
      "client): HEARTBEAT, COMMAND_LONG mode/arm with COMMAND_ACK, OFFBOARD after > 1 s of\n"
      "setpoints, offboard-loss failsafe -> land, ODOMETRY at the mocap rate, the rate loop on\n"
      "SET_ATTITUDE_TARGET. SIGUSR1 pauses the ODOMETRY stream, SIGUSR2 resumes it.\n"
      "One client at a time: the first sender of a HEARTBEAT or setpoint (sysid not 0 and not\n"
      "--sysid) becomes the client; the vehicle then answers and obeys only it (its address\n"
      "and sysid). A second client is ignored (counted) until the flight ends: touched down\n"
      "and disarmed, then 0.5 s on the ground, when the vehicle is put back at the scenario's\n"
      "start and the lock is released for the next client (--once exits instead); a client\n"
      "silent for 2 s while the vehicle is held disarmed at the start loses the lock too. Empty,\n"
      "oversize and malformed datagrams are counted and skipped; the counters are written at\n"
      "exit (event \"link\"). It listens on loopback by default: for another host give\n"
      "--listen udp://0.0.0.0:14580 or an interface's address.");
  cmd->add_option("--listen,-l", o->listen,
                  "Where to listen, udp://HOST:PORT (PX4 SITL's offboard port; `supertwist fly`'s "
                  "default --connect). Loopback by default; udp://0.0.0.0:PORT listens on every "
                  "interface")
      ->default_val("udp://127.0.0.1:14580");
  cmd->add_option("--scenario,-s", o->scenario,
                  "Scenario file (YAML): vehicle, sensors, rates, motor_faults, start")
      ->required();
  cmd->add_option("--realtime-factor", o->p.realtime_factor, "Simulated seconds per wall second")
      ->default_val(1.0)
      ->check(CLI::Range(0.01, 100.0));
  cmd->add_option("--com-of-loss-t", o->p.com_of_loss_t_s,
                  "Offboard-loss timeout COM_OF_LOSS_T [s]")
      ->default_val(1.0)
      ->check(CLI::Range(0.05, 60.0));
  cmd->add_option("--motor-loss", o->p.uniform_motor_loss,
                  "Per-motor effectiveness loss on every motor, in [0, 1) (a fault the bridge did "
                  "not cause)")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 0.99));
  cmd->add_option("--motor-loss-start", o->p.uniform_motor_loss_start_s,
                  "Start of --motor-loss [s, physics time]")
      ->default_val(5.0);
  cmd->add_option("--motor-loss-end", o->p.uniform_motor_loss_end_s,
                  "End of --motor-loss [s, physics time]")
      ->default_val(1e9);
  cmd->add_option("--motor-fault-period", o->p.motor_fault_period_s,
                  "Repeat the motor-fault schedule (motor_faults, --motor-loss) every this many "
                  "seconds of physics time (0: once)")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--odometry-frame", o->odometry_frame,
                  "ODOMETRY velocity frame: body (PX4 1.14) or local")
      ->check(CLI::IsMember({"body", "local"}))
      ->default_val("body");
  cmd->add_option("--clock-drift", o->p.clock_drift_ppm,
                  "The vehicle's boot clock (ODOMETRY and TIMESYNC stamps) runs this many parts "
                  "per million fast (negative: slow)")
      ->default_val(0.0)
      ->check(CLI::Range(-1000.0, 1000.0));
  cmd->add_flag("--no-timesync", o->no_timesync,
                "Neither answer nor send TIMESYNC (an autopilot without it: fly falls back to "
                "arrival times)");
  cmd->add_option("--events", o->events,
                  "Write events as JSON lines to this file (flushed per event)");
  cmd->add_option("--max-time", o->max_time,
                  "Exit after this many wall seconds (0: until SIGINT/SIGTERM)")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_flag("--once", o->once,
                "Exit (status 0) when the first flight has ended (touched down and disarmed, then "
                "0.5 s on the ground) instead of serving the next one");
  // Link impairment: what the vehicle sends (and with --impair-incoming what it
  // receives) goes through a lossy, slow, reordering network; --garbage-rate floods the peer.
  cmd->add_option("--drop", o->impair.drop, "Link impairment: probability a datagram is dropped")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--duplicate", o->impair.duplicate,
                  "Link impairment: probability a datagram is sent twice")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--delay", o->impair.delay_s,
                  "Link impairment: extra delay of every datagram [s]")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--delay-jitter", o->impair.jitter_s,
                  "Link impairment: uniform jitter +-this on the delay [s] (order kept)")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--reorder", o->impair.reorder,
                  "Link impairment: probability a datagram is held back --reorder-hold, so later "
                  "ones overtake it")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--reorder-hold", o->impair.reorder_hold_s,
                  "Link impairment: how long a reordered datagram is held [s]")
      ->default_val(0.02)
      ->check(CLI::Range(0.0001, 10.0));
  cmd->add_option("--impair-seed", o->impair.seed, "Link impairment: seed of its random generator")
      ->default_val(1);
  cmd->add_flag("--impair-incoming", o->impair_incoming,
                "Apply the same impairment (own seed) to what the vehicle receives, too");
  cmd->add_option("--garbage-rate", o->impair.garbage_rate_hz,
                  "Send this many garbage datagrams a second to the peer (random bytes, corrupted "
                  "and truncated frames)")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 100000.0));
  cmd->add_option("--garbage-bytes", o->impair.garbage_bytes,
                  "Length of a random-bytes garbage datagram")
      ->default_val(64)
      ->check(CLI::Range(1, 512));
  cmd->add_option("--sysid", o->p.sysid, "Vehicle system id")->default_val(1);
  cmd->add_option("--gcs-sysid", o->p.gcs_sysid,
                  "The pilot's ground station: COMMAND_LONG from this system id is obeyed from any "
                  "address, without an acknowledgement (0: none; only the client is obeyed)")
      ->default_val(0)
      ->check(CLI::Range(0, 255));
  cmd->add_option(
         "--signing-key", o->signing_key,
         "MAVLink 2 message signing: a 32-byte key as 64 hexadecimal characters, or a file "
         "holding them (better: a command line is visible to other users). Every frame "
         "sent is signed; unsigned, badly signed and replayed frames are rejected and "
         "counted (the link event). The client (and --gcs-sysid) needs the same key")
      ->type_name("KEY|FILE");
  cmd->add_flag("--quiet,-q", o->quiet, "No event lines on stderr");
  cmd->callback([o, &exit_code]() {
    const experiment::Scenario s = experiment::load_scenario(o->scenario);
    sitl::SitlParams p = o->p;
    p.serve_next_flight = !o->once;
    p.timesync = !o->no_timesync;
    p.signing = signing_option(o->signing_key);
    p.odometry_child_frame =
        o->odometry_frame == "local" ? mavlink::kMavFrameLocalNed : mavlink::kMavFrameBodyFrd;
    mavlink::UdpPacketIo io(mavlink::UdpLink::listen(o->listen));
    mavlink::MonotonicClock clock;
    const bool impaired = o->impair.impairs() || o->impair.garbage_rate_hz > 0;
    std::unique_ptr<sitl::ImpairedPacketIo> impaired_io;
    if (impaired) {
      sitl::ImpairmentParams in = o->impair;
      in.garbage_rate_hz = 0;
      impaired_io = std::make_unique<sitl::ImpairedPacketIo>(io, clock, o->impair,
                                                             o->impair_incoming ? &in : nullptr);
    }
    sitl::SitlVehicle vehicle(vehicle_from_scenario(s), p,
                              impaired ? static_cast<mavlink::PacketIo&>(*impaired_io) : io, clock);
    std::signal(SIGINT, on_sitl_stop);
    std::signal(SIGTERM, on_sitl_stop);
    std::signal(SIGUSR1, on_sitl_pause);
    std::signal(SIGUSR2, on_sitl_resume);
    if (!o->quiet) {
      std::fprintf(stderr, "[sitl] %s listening on %s (%gx real time%s)\n", s.name.c_str(),
                   io.link().local().to_string().c_str(), p.realtime_factor,
                   p.signing ? ", signed" : "");
      if (impaired) {
        const sitl::ImpairmentParams& q = o->impair;
        std::fprintf(stderr,
                     "[sitl] link impaired (%s): drop %g, duplicate %g, delay %g s +- %g s, "
                     "reorder %g (hold %g s), seed %llu; garbage %g/s of %zu bytes\n",
                     o->impair_incoming ? "both ways" : "outgoing", q.drop, q.duplicate, q.delay_s,
                     q.jitter_s, q.reorder, q.reorder_hold_s,
                     static_cast<unsigned long long>(q.seed), q.garbage_rate_hz, q.garbage_bytes);
      }
    }
    sitl::SitlRunOptions ro;
    ro.events_path = o->events;
    ro.quiet = o->quiet;
    ro.max_wall_s = o->max_time;
    ro.once = o->once;
    ro.stop = &g_sitl_stop;
    ro.pause = &g_sitl_pause;
    ro.impairment = impaired_io.get();
    exit_code = sitl::run_sitl_realtime(vehicle, ro);
  });
}

}  // namespace supertwist::cli
