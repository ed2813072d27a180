#!/usr/bin/env bash
# `supertwist sitl` + `supertwist fly` end to end on loopback, in real time, flying
# examples/fly_short.yaml (20 s abrupt-additive: fault 5-16 s, compensation off at 12 s). One case
# per call, so ctest reports them separately:
#   flight  sitl --once as README shows it: the flight completes (status completed, exit 0); the RMS
#           altitude error with the fault on and compensation on (5-12 s) is within 1.5x of the same
#           scenario flown in-process by `supertwist run`; sitl then exits by itself (status 0).
#           Also: fly's default --connect is sitl's default --listen (udp://127.0.0.1:14580).
#   twoflights  two fly runs one after the other against one sitl: both complete; between them sitl
#           reports the end of the first flight and is ready for the next, and keeps running.
#   kill    SIGKILL to fly mid-flight: sitl switches to AUTO.LAND within COM_OF_LOSS_T + 0.5 s of
#           the kill, then touches down, disarms and is ready for the next flight.
#   pause   SIGUSR1 to sitl (ODOMETRY stops): fly commands hover within 150 ms, then lands blind:
#           status aborted ("state lost"), exit 1.
#   sigint  SIGINT to fly mid-flight: it lands (controlled descent), status aborted ("interrupted by
#           the user (SIGINT)"), exit 0, with the log written.
#   novehicle  nobody answers: fly gives up after --startup-timeout, exit 1, nothing armed, a
#           summary with status not_flown saying why, no phase errors, a log.csv with the header
#           only; a bad URL, a bad --bind, loopback towards another host and a hard-touchdown
#           limit under the landing speed are bad input (exit 2).
# Random free ports; every process is killed on exit, whatever happens.
set -euo pipefail
cli=$1
work=$2
case_name=$3
source "$(dirname "${BASH_SOURCE[0]}")/loopback.sh" "$work"

scenario=$fly_short
mono() { /usr/bin/python3 -c 'import time; print(time.monotonic())'; }

sitl_args=(--max-time 60)
case "$case_name" in
flight) sitl_args=(--once --max-time 60) ;;
twoflights) sitl_args=(--max-time 110) ;;
esac
"$cli" sitl --listen "udp://127.0.0.1:$port" --scenario "$scenario" --events "$work/sitl_events.jsonl" \
  "${sitl_args[@]}" 2> "$work/sitl.err" &
sitl_pid=$!
pids+=("$sitl_pid")
sleep 0.3
if [ "$case_name" = novehicle ]; then kill -9 "$sitl_pid"; fi

fly_args=(fly --connect "udp://127.0.0.1:$port" --scenario "$scenario" --arm --out "$work/fly" --quiet)

case "$case_name" in
flight)
  # The defaults agree: `sitl &` then `fly` finds it.
  # (the help text is captured whole: grep -q on a pipe would cut a long help short with SIGPIPE)
  grep -q 'connect.*udp://127.0.0.1:14580' <<< "$("$cli" fly --help)" || { echo "fly's --connect default"; exit 1; }
  grep -q 'listen.*udp://127.0.0.1:14580' <<< "$("$cli" sitl --help)" || { echo "sitl's --listen default"; exit 1; }
  timeout 60 "$cli" "${fly_args[@]}" 2> "$work/fly.err" || { cat "$work/fly.err"; exit 1; }
  # --once: sitl exits by itself, status 0, soon after the landing.
  for ((i = 0; i < 100; i++)); do kill -0 "$sitl_pid" 2>/dev/null || break; sleep 0.05; done
  if kill -0 "$sitl_pid" 2>/dev/null; then echo "sitl --once still running 5 s after fly"; cat "$work/sitl.err"; exit 1; fi
  wait "$sitl_pid" || { echo "sitl --once exited non-zero"; cat "$work/sitl.err"; exit 1; }
  grep -q "once: the flight has ended, exiting" "$work/sitl.err" || { cat "$work/sitl.err"; exit 1; }
  "$cli" run "$scenario" --out "$work/run" --quiet
  /usr/bin/python3 - "$work" <<'PY'
import csv, json, sys
w = sys.argv[1]
fly = json.load(open(f"{w}/fly/summary.json"))
run = json.load(open(f"{w}/run/summary.json"))
assert fly["status"] == "completed" and fly["complete"] is True and fly["failure"] is None, fly["failure"]
assert fly["fly"]["failed"] is False, fly["fly"]
assert fly["fly"]["failsafes"] == [], fly["fly"]["failsafes"]
events = [e["event"] for e in fly["fly"]["events"]]
order = ["vehicle_found", "offboard_requested", "offboard_confirmed", "arm_requested", "armed", "mission_start",
         "mission_complete", "landing", "landed"]
assert [e for e in events if e in order] == order, events
a, b = fly["phases"][1]["rms_ez"], run["phases"][1]["rms_ez"]
ratio = a / b
t = fly["fly"]["loop_timing"]
print(f"fault on, compensation on (5-12 s): rms_ez fly {a:.4f} m, run {b:.4f} m, ratio {ratio:.2f}")
print(f"loop: {t['cycles']} cycles, jitter p50 {t['jitter_p50_us']:.1f} us, p99 {t['jitter_p99_us']:.1f} us, "
      f"max {t['jitter_max_us']:.1f} us, deadline misses {t['deadline_misses']}")
assert ratio < 1.5, ratio
assert fly["phases"][2]["rms_ez"] > 3 * a, fly["phases"]      # compensation off: visibly worse
link = fly["fly"]["link"]
assert link["foreign_address"] == 0 and link["malformed"] == 0 and link["states"] > 2000, link
rows = list(csv.reader(open(f"{w}/fly/log.csv")))
assert rows[0][:34] == ["t","x","y","z","vx","vy","vz","phi","theta","psi","p","q","r","xd","yd","zd","ex","ey","ez",
                        "f_th","throttle","f_loss","f_loss_hat","dk_hat","e_v","phi_d","theta_d","psi_d","p_d","q_d","r_d",
                        "fault_active","comp_active","alarm"], rows[0]
assert len(rows) - 1 == fly["rows"], (len(rows), fly["rows"])
f_loss = [float(r[21]) for r in rows[1:] if 6 <= float(r[0]) < 15.9]
assert all(abs(v - 0.8) < 1e-9 for v in f_loss), "f_loss must be M * 1.0 m/s^2 on the plateau"
sitl = [json.loads(l) for l in open(f"{w}/sitl_events.jsonl")]
names = [e["event"] for e in sitl]
assert "touchdown" in names and names.count("flight_ended") == 1 and "ready" not in names, names
PY
  ;;
twoflights)
  # The second fly starts as soon as the first has exited: it waits (streaming heartbeats) until
  # sitl, having seen the stream stop, is back at the start.
  for n in 1 2; do
    rc=0
    timeout 60 "$cli" fly --connect "udp://127.0.0.1:$port" --scenario "$scenario" --arm --out "$work/fly$n" \
      --quiet 2> "$work/fly$n.err" || rc=$?
    [ "$rc" -eq 0 ] || { echo "flight $n: fly exited $rc"; cat "$work/fly$n.err"; exit 1; }
  done
  wait_for "$work/sitl_events.jsonl" '"flight_ended".*flight 2 ended' 5
  kill -0 "$sitl_pid" 2>/dev/null || { echo "sitl exited after two flights"; cat "$work/sitl.err"; exit 1; }
  /usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
for n in (1, 2):
    s = json.load(open(f"{w}/fly{n}/summary.json"))
    assert s["status"] == "completed" and s["complete"] is True, (n, s["status"], s["failure"])
    print(f"flight {n}: completed, rms_ez 5-12 s {s['phases'][1]['rms_ez']:.4f} m")
sitl = [json.loads(l) for l in open(f"{w}/sitl_events.jsonl")]
names = [e["event"] for e in sitl]
assert names.count("physics_start") == 2 and names.count("flight_ended") == 2 and names.count("ready") == 2, names
ready = [e for e in sitl if e["event"] == "ready"]
assert "ready for the next flight" in ready[0]["text"], ready[0]
second_start = [e for e in sitl if e["event"] == "physics_start"][1]
assert ready[0]["mono_s"] < second_start["mono_s"], (ready[0], second_start)
assert second_start["sim_t"] == 0, second_start
PY
  ;;
kill)
  "$cli" "${fly_args[@]}" 2> "$work/fly.err" &
  fly_pid=$!
  pids+=("$fly_pid")
  wait_for "$work/fly.err" mission_start 10
  sleep 3
  t_kill=$(mono)  # taken just before the kill, so the bound is not loosened by python's start-up
  kill -9 "$fly_pid"
  wait_for "$work/sitl_events.jsonl" '"ready"' 15
  /usr/bin/python3 - "$work" "$t_kill" <<'PY'
import csv, json, sys
w, t_kill = sys.argv[1], float(sys.argv[2])
ev = [json.loads(l) for l in open(f"{w}/sitl_events.jsonl")]
first = lambda name: next(e for e in ev if e["event"] == name)
loss, land, down = first("offboard_loss"), first("mode_land"), first("touchdown")
dt = land["mono_s"] - t_kill
print(f"offboard loss -> AUTO.LAND {dt:.3f} s after SIGKILL (bound 1.5 s); touchdown {down['mono_s'] - t_kill:.2f} s after")
assert 0.9 < dt <= 1.5, dt
assert any(e["event"] == "disarmed" for e in ev), ev
# The killed fly left a valid partial log: a header and whole rows.
rows = list(csv.reader(open(f"{w}/fly/log.csv")))
assert len(rows) > 200 and all(len(r) == len(rows[0]) for r in rows), len(rows)
# The next client can fly: sitl is back at the start once the vehicle is down and nobody streams.
names = [e["event"] for e in ev]
assert names.index("touchdown") < names.index("flight_ended") < names.index("ready"), names
PY
  ;;
pause)
  "$cli" "${fly_args[@]}" 2> "$work/fly.err" &
  fly_pid=$!
  pids+=("$fly_pid")
  wait_for "$work/fly.err" mission_start 10
  sleep 3
  kill -USR1 "$sitl_pid"
  for ((i = 0; i < 300; i++)); do kill -0 "$fly_pid" 2>/dev/null || break; sleep 0.05; done
  if kill -0 "$fly_pid" 2>/dev/null; then echo "fly did not finish after the stream stopped"; exit 1; fi
  rc=0
  wait "$fly_pid" || rc=$?
  [ "$rc" -eq 1 ] || { echo "a blind land must exit 1, got $rc"; cat "$work/fly.err"; exit 1; }
  /usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
s = json.load(open(f"{w}/fly/summary.json"))
sitl = [json.loads(l) for l in open(f"{w}/sitl_events.jsonl")]
paused = next(e for e in sitl if e["event"] == "odometry_paused")["mono_s"]
ev = {e["event"]: e for e in s["fly"]["events"]}
hover = ev["state_timeout"]["mono_s"] - paused
land = ev["blind_land"]["mono_s"] - paused
# The state's age runs from its sample instant (TIMESYNC): the last one was taken the mocap latency
# (10 ms) and up to a mocap period before the pause; --state-timeout is 0.25 s.
print(f"ODOMETRY paused -> hover {1e3 * hover:.1f} ms (bound 200-300 ms), -> land {land:.3f} s")
assert 0.2 < hover <= 0.3, hover
assert 1.2 < land < 1.45, land
assert [f["event"] for f in s["fly"]["failsafes"]] == ["state_timeout", "blind_land"], s["fly"]["failsafes"]
assert "landed" in ev
assert s["status"] == "aborted" and s["complete"] is False and s["failure"].startswith("state lost at t = "), s["failure"]
PY
  grep -q "WARN state_timeout" "$work/fly.err" || { echo "no failsafe line on stderr"; exit 1; }
  grep -q "^\[fly\] aborted: state lost" "$work/fly.err" || { echo "no status line on stderr"; cat "$work/fly.err"; exit 1; }
  ;;
sigint)
  "$cli" "${fly_args[@]}" 2> "$work/fly.err" &
  fly_pid=$!
  pids+=("$fly_pid")
  wait_for "$work/fly.err" mission_start 10
  sleep 3
  kill -INT "$fly_pid"
  for ((i = 0; i < 300; i++)); do kill -0 "$fly_pid" 2>/dev/null || break; sleep 0.05; done
  if kill -0 "$fly_pid" 2>/dev/null; then echo "fly did not land and exit after SIGINT"; exit 1; fi
  wait "$fly_pid" || { echo "fly exited non-zero after SIGINT"; cat "$work/fly.err"; exit 1; }
  /usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
s = json.load(open(f"{w}/fly/summary.json"))
ev = [e["event"] for e in s["fly"]["events"]]
assert [f["event"] for f in s["fly"]["failsafes"]] == ["interrupt"], s["fly"]["failsafes"]
assert s["status"] == "aborted" and s["complete"] is False, s["status"]
assert s["failure"].startswith("interrupted by the user (SIGINT) at t = "), s["failure"]
assert ev.index("interrupt") < ev.index("landing") < ev.index("landed"), ev
sitl = [json.loads(l) for l in open(f"{w}/sitl_events.jsonl")]
down = next(e for e in sitl if e["event"] == "touchdown")
assert not any(e["event"] == "offboard_loss" for e in sitl if e["mono_s"] < down["mono_s"]), sitl
print(f"SIGINT -> landed, touchdown: {down['text']}")
PY
  ;;
novehicle)
  rc=0
  timeout 20 "$cli" "${fly_args[@]}" --startup-timeout 1 2> "$work/fly.err" || rc=$?
  [ "$rc" -eq 1 ] || { echo "expected exit 1 without a vehicle, got $rc"; cat "$work/fly.err"; exit 1; }
  grep -q "startup_failed" "$work/fly.err" || { echo "no startup_failed line"; exit 1; }
  /usr/bin/python3 - "$work" <<'PY'
import csv, json, sys
w = sys.argv[1]
s = json.load(open(f"{w}/fly/summary.json"))
assert s["status"] == "not_flown" and s["complete"] is False, s["status"]
assert s["failure"] == "start-up failed: no vehicle (HEARTBEAT + state) within 1.0 s", s["failure"]
assert s["fly"]["failed"] is True and s["rows"] == 0, s["fly"]
assert s["timing"]["real_time_factor"] == 0, s["timing"]
assert all(p["samples"] == 0 and p["rms_ez"] is None and p["rms_e"] is None and p["max_abs_ez"] is None
           for p in s["phases"]), s["phases"]
assert s["fly"]["link"]["commands_sent"] == 0 and s["fly"]["link"]["setpoints_sent"] == 0, s["fly"]["link"]
rows = list(csv.reader(open(f"{w}/fly/log.csv")))
assert len(rows) == 1 and rows[0][:2] == ["t", "x"] and rows[0][-1] == "offboard", rows
PY
  rc=0
  "$cli" fly --connect "udp://127.0.0.1" --scenario "$scenario" --out "$work/bad" 2> "$work/bad.err" || rc=$?
  [ "$rc" -eq 2 ] || { echo "expected exit 2 for a bad URL, got $rc"; exit 1; }
  grep -q "missing ':PORT'" "$work/bad.err" || { cat "$work/bad.err"; exit 1; }
  [ ! -e "$work/bad" ] || { echo "bad input left $work/bad behind"; exit 1; }
  # A bind address that is not one, or loopback (the default) towards another host: bad input too.
  bad_bind() {  # bad_bind EXPECTED-TEXT fly-options...
    local want=$1 rc=0
    shift
    "$cli" fly "$@" --scenario "$scenario" --out "$work/bad" 2> "$work/bad.err" || rc=$?
    [ "$rc" -eq 2 ] || { echo "expected exit 2 for $*, got $rc"; cat "$work/bad.err"; exit 1; }
    grep -q -- "$want" "$work/bad.err" || { echo "expected '$want'"; cat "$work/bad.err"; exit 1; }
    [ "$(wc -l < "$work/bad.err")" -eq 1 ] || { cat "$work/bad.err"; exit 1; }
    [ ! -e "$work/bad" ] || { echo "bad input left $work/bad behind"; exit 1; }
  }
  bad_bind "'eth0' is not an IPv4 address" --bind eth0
  bad_bind "127.0.0.1 (loopback) cannot reach 192.0.2.7:14580" --connect udp://192.0.2.7:14580
  bad_bind "--hard-touchdown: must be greater than --land-speed" --land-speed 2 --hard-touchdown 1.5
  ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac
echo "fly/sitl $case_name: ok"
