#!/usr/bin/env bash
# `supertwist fly` through `supertwist sitl`'s link impairment on loopback, in real time (README
# "the bridge under bad conditions"). One case per call, so ctest reports them separately:
#   loss     20 % of the vehicle's datagrams dropped, 50 ms extra delay (±5 ms jitter, order kept),
#            1 % duplicated: the 20 s flight completes with no failsafe, and the RMS altitude error
#            with the fault on and compensation on (5-12 s) is within 2x of `supertwist run`.
#   cut      the same bad link, then the ODOMETRY stream cut (SIGUSR1): fly hovers when the last
#            state's age (from its timestamp, through TIMESYNC) passes --state-timeout (0.25 s),
#            200-300 ms after the cut, lands blind --land-after later,
#            and these are the only failsafes (the bad link alone never fired one); status
#            aborted ("state lost"), exit 1.
#   garbage  2000 garbage datagrams/s from the vehicle's own address (random bytes, corrupted and
#            truncated frames): the flight completes with no failsafe, the 200 Hz loop misses
#            < 0.1 % of its deadlines, and fly counted the garbage (link: malformed, garbage_bytes).
#            The loop's own work must stay under 1 ms (p99); if only the deadline bound fails (a host
#            that wakes the loop late), the case flies once more and must pass then.
# fly runs with --rt-priority 50 (SCHED_FIFO + mlockall) when this process may use SCHED_FIFO
# (root), as README recommends for a companion computer; otherwise normal scheduling.
# All cases fly examples/fly_short.yaml. Random free port; every process is killed on exit,
# whatever happens.
set -euo pipefail
cli=$1
work=$2
case_name=$3
source "$(dirname "${BASH_SOURCE[0]}")/loopback.sh" "$work"

scenario=$fly_short

bad_link=(--drop 0.2 --delay 0.05 --delay-jitter 0.005 --duplicate 0.01 --impair-seed 8)
case "$case_name" in
loss | cut) impair=("${bad_link[@]}") ;;
garbage) impair=(--garbage-rate 2000 --garbage-bytes 64 --impair-seed 8) ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac

start_sitl() {
  "$cli" sitl --listen "udp://127.0.0.1:$port" --scenario "$scenario" --events "$work/sitl_events.jsonl" \
    --max-time 90 "${impair[@]}" 2> "$work/sitl.err" &
  sitl_pid=$!
  pids+=("$sitl_pid")
  sleep 0.3
}

fly_args=(fly --connect "udp://127.0.0.1:$port" --scenario "$scenario" --arm --out "$work/fly" --quiet "${rt[@]}")
stop_sitl() {  # SIGTERM: sitl writes its link_impairment counters and exits
  kill -TERM "$sitl_pid"
  for ((i = 0; i < 100; i++)); do kill -0 "$sitl_pid" 2>/dev/null || break; sleep 0.05; done
  wait "$sitl_pid" || { echo "sitl exited non-zero"; cat "$work/sitl.err"; exit 1; }
}

case "$case_name" in
loss | garbage)
  fly_once() {
    start_sitl
    timeout 80 "$cli" "${fly_args[@]}" 2> "$work/fly.err" || { cat "$work/fly.err"; return 1; }
    stop_sitl
    "$cli" run "$scenario" --out "$work/run" --quiet
    /usr/bin/python3 - "$work" "$case_name" "${#rt[@]}" <<'PY'
import json, sys
w, case, rt = sys.argv[1], sys.argv[2], sys.argv[3] != "0"
fly = json.load(open(f"{w}/fly/summary.json"))
run = json.load(open(f"{w}/run/summary.json"))
imp = next(json.loads(l) for l in open(f"{w}/sitl_events.jsonl") if '"link_impairment"' in l)
assert fly["status"] == "completed" and fly["complete"] is True and fly["failure"] is None, fly["failure"]
assert fly["fly"]["failed"] is False, fly["fly"]
assert fly["fly"]["failsafes"] == [], fly["fly"]["failsafes"]
events = [e["event"] for e in fly["fly"]["events"]]
assert "mission_complete" in events and "landed" in events, events
a, b = fly["phases"][1]["rms_ez"], run["phases"][1]["rms_ez"]
t, link, out, g = fly["fly"]["loop_timing"], fly["fly"]["link"], imp["outgoing"], imp["garbage"]
miss = t["deadline_misses"] / t["cycles"]
print(f"{case}: sitl sent {out['offered']} datagrams: {out['dropped']} dropped, {out['duplicated']} duplicated, "
      f"{out['delayed']} delayed, {out['overflow']} overflow; garbage {g['sent']} datagrams ({g['bytes']} bytes)")
print(f"{case}: rms_ez 5-12 s fly {a:.4f} m, run {b:.4f} m, ratio {a / b:.2f}; fly link: {link}")
print(f"{case}: loop {'SCHED_FIFO 50' if rt else 'SCHED_OTHER'}: {t['cycles']} cycles, jitter p99 {t['jitter_p99_us']:.0f} us, "
      f"max {t['jitter_max_us']:.0f} us, deadline misses {t['deadline_misses']} ({100 * miss:.3f} %)")
assert out["overflow"] == 0, out
if case == "loss":
    assert 0.17 < out["dropped"] / out["offered"] < 0.23, out
    assert out["delayed"] >= out["offered"] - out["dropped"] - 1, out  # every datagram kept was delayed
    assert a / b < 2.0, (a, b)
else:
    assert g["sent"] > 2000 * 20, g  # 2000/s for the whole flight (>= 20 s)
    # Every garbage datagram reached fly's parser: counted as a datagram that gave no frame.
    junk = link["datagrams"] - link["frames"] - link["before_vehicle"]
    assert junk >= 0.95 * g["sent"], (junk, g)
    assert link["malformed"] > 0.2 * g["sent"] and link["garbage_bytes"] > 0, link
    assert link["foreign_address"] == 0 and link["rejected_states"] == 0, link
    assert a / b < 1.5, (a, b)
    assert t["work_p99_us"] < 1000, t  # the flood's parsing takes < 20 % of a period
    if miss >= 0.001:
        print(f"{case}: deadline misses {100 * miss:.3f} % >= 0.1 % (lateness max {t['lateness_max_us']:.0f} us, "
              f"work max {t['work_max_us']:.0f} us)")
        sys.exit(3)
PY
  }
  # The machine is shared: a loaded host can wake even a SCHED_FIFO loop late (lateness, not work).
  # If only the deadline bound failed, and the loop's own work stayed small, fly once more and
  # report both.
  rc=0
  fly_once || rc=$?
  if [ "$rc" -eq 3 ]; then
    echo "$case_name: deadline bound missed once; flying again"
    rc=0
    fly_once || rc=$?
  fi
  [ "$rc" -eq 0 ] || exit 1
  ;;
cut)
  start_sitl
  "$cli" "${fly_args[@]}" 2> "$work/fly.err" &
  fly_pid=$!
  pids+=("$fly_pid")
  wait_for "$work/fly.err" mission_start 15
  sleep 4
  kill -USR1 "$sitl_pid"
  for ((i = 0; i < 300; i++)); do kill -0 "$fly_pid" 2>/dev/null || break; sleep 0.05; done
  if kill -0 "$fly_pid" 2>/dev/null; then echo "fly did not finish after the stream was cut"; exit 1; fi
  rc=0
  wait "$fly_pid" || rc=$?
  [ "$rc" -eq 1 ] || { echo "a blind land must exit 1, got $rc"; cat "$work/fly.err"; exit 1; }
  stop_sitl
  /usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
s = json.load(open(f"{w}/fly/summary.json"))
sitl = [json.loads(l) for l in open(f"{w}/sitl_events.jsonl")]
cut = next(e for e in sitl if e["event"] == "odometry_paused")["mono_s"]
imp = next(e for e in sitl if e["event"] == "link_impairment")["outgoing"]
ev = {e["event"]: e for e in s["fly"]["events"]}
hover = ev["state_timeout"]["mono_s"] - cut
land = ev["blind_land"]["mono_s"] - cut
print(f"cut under 20 % loss + 50 ms delay: hover {1e3 * hover:.1f} ms after the cut (bound 200-300 ms), "
      f"blind land {land:.3f} s after; sitl dropped {imp['dropped']} of {imp['offered']}")
assert [f["event"] for f in s["fly"]["failsafes"]] == ["state_timeout", "blind_land"], s["fly"]["failsafes"]
assert ev["state_timeout"]["t"] > 3.5, ev["state_timeout"]  # nothing fired before the cut
assert 0.2 < hover <= 0.3, hover
assert 1.2 < land < 1.45, land
assert "landed" in ev
assert s["status"] == "aborted" and s["complete"] is False and s["failure"].startswith("state lost"), s["failure"]
PY
  ;;
esac
echo "fly/sitl impaired $case_name: ok"
