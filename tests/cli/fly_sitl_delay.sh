#!/usr/bin/env bash
# `supertwist fly` through a slow link from `supertwist sitl`, in real time (README "State age"):
# TIMESYNC, the states' ages and the prediction. One case per call, so ctest reports them
# separately; both fly examples/fly_short.yaml and compare the RMS altitude error with the fault
# on and compensation on (5-12 s) with `supertwist run` of the same file.
#   age    50 ms each way (--impair-incoming), +-2 ms jitter, 10 % lost, the vehicle's clock
#          50 ppm fast and offset by the machine's uptime: fly's clock offset agrees with the
#          vehicle's estimate of ours, the median age of a state on arrival is within 2 ms of
#          what sitl imposes (the sample's age when sitl sent it + 50 ms), the flight completes.
#   delay  100 ms on what the vehicle sends, 10 % lost (sitl --delay 0.1 --drop 0.1): the
#          flight completes, every controller step of the mission runs on a predicted state, and
#          the error stays within 2.2x of `run`'s.
# Random free port; every process is killed on exit, whatever happens.
set -euo pipefail
cli=$1
work=$2
case_name=$3
source "$(dirname "${BASH_SOURCE[0]}")/loopback.sh" "$work"

scenario=$fly_short

case "$case_name" in
age) impair=(--delay 0.05 --delay-jitter 0.002 --impair-incoming --drop 0.1 --clock-drift 50 --impair-seed 3) ;;
delay) impair=(--delay 0.1 --drop 0.1) ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac

"$cli" sitl --listen "udp://127.0.0.1:$port" --scenario "$scenario" --events "$work/sitl_events.jsonl" \
  --once --max-time 90 "${impair[@]}" 2> "$work/sitl.err" &
sitl_pid=$!
pids+=("$sitl_pid")
sleep 0.3
timeout 80 "$cli" fly --connect "udp://127.0.0.1:$port" --scenario "$scenario" --arm --out "$work/fly" \
  --quiet "${rt[@]}" 2> "$work/fly.err" || { cat "$work/fly.err"; exit 1; }
# sitl --once exits by itself when the flight has ended (its "link" event, with its TIMESYNC
# estimate, is the last thing it writes).
for ((i = 0; i < 100; i++)); do kill -0 "$sitl_pid" 2>/dev/null || break; sleep 0.05; done
kill -TERM "$sitl_pid" 2>/dev/null || true
wait "$sitl_pid" || { echo "sitl exited non-zero"; cat "$work/sitl.err"; exit 1; }
"$cli" run "$scenario" --out "$work/run" --quiet

/usr/bin/python3 - "$work" "$case_name" <<'PY'
import json, sys
w, case = sys.argv[1], sys.argv[2]
fly = json.load(open(f"{w}/fly/summary.json"))
run = json.load(open(f"{w}/run/summary.json"))
sitl = [json.loads(l) for l in open(f"{w}/sitl_events.jsonl")]
vlink = next(e for e in sitl if e["event"] == "link")
link = fly["fly"]["link"]
assert fly["status"] == "completed" and fly["failure"] is None, fly["failure"]
assert fly["fly"]["failsafes"] == [], fly["fly"]["failsafes"]
assert link["time_source"] == "timesync" and link["predict"] is True, link
a, b = fly["phases"][1]["rms_ez"], run["phases"][1]["rms_ez"]
age = link["arrival_age_s"]["median"]
sent = vlink["odometry_send_age_s"]["median"]
print(f"{case}: rms_ez 5-12 s fly {a:.4f} m, run {b:.4f} m, ratio {a / b:.2f}")
print(f"{case}: state age on arrival: median {1e3 * age:.2f} ms, p99 {1e3 * link['arrival_age_s']['p99']:.2f} ms; "
      f"in use: median {1e3 * link['state_age_s']['median']:.2f} ms; sitl sent its samples {1e3 * sent:.2f} ms old")
print(f"{case}: round trip {1e3 * link['round_trip_s']:.1f} ms, command delay {1e3 * link['command_delay_s']:.1f} ms, "
      f"clock offset {link['clock_offset_s']:.6f} s (sitl: {vlink['timesync']['client_offset_s']:.6f} s), "
      f"drift {link['clock_drift_ppm']:.1f} ppm; {link['predicted_steps']} predicted steps")
t = fly["fly"]["loop_timing"]
print(f"{case}: loop jitter p99 {t['jitter_p99_us']:.0f} us, work p99 {t['work_p99_us']:.0f} us, "
      f"deadline misses {t['deadline_misses']} of {t['cycles']}")
mission_steps = sum(1 for _ in open(f"{w}/fly/log.csv")) - 1
assert link["predicted_steps"] > 0.8 * 20 * 200, (link["predicted_steps"], mission_steps)
if case == "age":
    # The vehicle's offset is of our clock against its own: the same offset, the other sign.
    assert abs(link["clock_offset_s"] + vlink["timesync"]["client_offset_s"]) < 0.002, (link, vlink["timesync"])
    assert abs(link["clock_offset_s"]) > 1.0, link  # the vehicle's boot clock is not ours
    assert abs(age - (sent + 0.05)) <= 0.002, (age, sent)
    assert a / b < 2.0, (a, b)
else:
    # One way only: TIMESYNC splits the round trip in two, so the age on arrival reads 50 ms
    # short and the command delay 50 ms long; the two add up to the 100 ms the link imposes.
    assert abs(age + link["command_delay_s"] - (sent + 0.1)) <= 0.003, (age, link["command_delay_s"], sent)
    assert a / b < 2.2, (a, b)
PY
echo "fly/sitl delay $case_name: ok"
