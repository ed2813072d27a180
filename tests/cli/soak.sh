#!/usr/bin/env bash
# Soak test: `supertwist fly` flies DURATION seconds (default 600) through
# `supertwist sitl` on loopback, in real time, over a bad link with faults on a repeating schedule:
#   link    both ways: 15 % dropped, 20 ms ± 5 ms extra delay, 1 % duplicated, 1 % reordered;
#           plus 200 garbage datagrams/s to fly (random bytes, corrupted and truncated frames);
#   faults  the bridge's additive loss 0.5 m/s^2 from 10 s to the end (compensation on), and
#           sitl's motor faults every minute: motor 1 loses 25 % from 20-35 s, motor 3 20 % from
#           40-50 s of each minute (--motor-fault-period 60).
# fly's RSS (/proc/PID/status VmRSS) is sampled every 5 s (sitl's too, reported). Asserts:
#   - no crash: both processes alive until the mission ends, fly exits 0, sitl exits 0 on SIGTERM;
#   - the mission completes; the only failsafes allowed are brief hovers on a stale state
#     (state_timeout, each recovered within 0.5 s), nothing that lands;
#   - RSS at the end of the mission within 5 % of RSS one minute into it;
#   - deadline misses < 0.1 % of the 200 Hz periods.
# fly runs with --rt-priority 50 (SCHED_FIFO + mlockall) and sitl under chrt -f 40 when they may
# (root), as README recommends: then the soak's bounds hold while the host does other work (CI runs
# the sanitizer suite beside it).
# mlockall also makes RSS count every page the process has allocated, so the RSS check sees any
# growth. Without it, RSS also grows by the pages of fly's pre-reserved flight log as they are
# first written (292 bytes per 200 Hz row: LogRow, BridgeRowExtra, loop timing); that expected
# growth is then subtracted before the 5 % check (and reported).
# Not part of `make test` (ctest label soak, excluded there); .ci/run runs it after `make test`.
# Usage: soak.sh CLI WORKDIR [DURATION_S]. Random free port; every process is killed on exit.
set -euo pipefail
cli=$1
work=$2
duration=${3:-600}
source "$(dirname "${BASH_SOURCE[0]}")/loopback.sh" "$work"

/usr/bin/python3 - "$work/soak.yaml" "$duration" <<'PY'
import sys
path, d = sys.argv[1], float(sys.argv[2])
phases = [[60.0 * k, min(60.0 * (k + 1), d)] for k in range(int((d + 59.999) // 60))]
open(path, "w").write(f"""name: soak
duration: {d:g}
fault: {{type: additive, shape: abrupt, magnitude: 0.5, start: 10, end: {d - 5:g}}}
compensation: {{on: 0, off: never}}
motor_faults: [{{motor: 1, dk: 0.25, start: 20, end: 35}}, {{motor: 3, dk: 0.2, start: 40, end: 50}}]
phases: {phases}
""")
PY

"${sitl_rt[@]}" "$cli" sitl --listen "udp://127.0.0.1:$port" --scenario "$work/soak.yaml" --events "$work/sitl_events.jsonl" \
  --max-time "$((duration + 180))" --motor-fault-period 60 \
  --drop 0.15 --delay 0.02 --delay-jitter 0.005 --duplicate 0.01 --reorder 0.01 --impair-incoming \
  --garbage-rate 200 --impair-seed 2026 2> "$work/sitl.err" &
sitl_pid=$!
pids+=("$sitl_pid")
sleep 0.3

"$cli" fly --connect "udp://127.0.0.1:$port" --scenario "$work/soak.yaml" --arm --out "$work/fly" --quiet \
  "${rt[@]}" 2> "$work/fly.err" &
fly_pid=$!
pids+=("$fly_pid")

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
now_s() { date +%s.%N; }

# Wait for the mission to start (fly prints its events on stderr even with --quiet).
for ((i = 0; i < 400; i++)); do
  grep -q mission_start "$work/fly.err" 2>/dev/null && break
  kill -0 "$fly_pid" 2>/dev/null || { echo "fly exited before the mission started"; cat "$work/fly.err"; exit 1; }
  sleep 0.05
done
grep -q mission_start "$work/fly.err" || { echo "no mission_start"; cat "$work/fly.err"; exit 1; }
t0=$(now_s)
echo "t_s,fly_rss_kb,sitl_rss_kb" > "$work/rss.csv"
sitl_died=0
deadline=$((duration + 120))
while kill -0 "$fly_pid" 2>/dev/null; do
  t=$(/usr/bin/python3 -c "print(f'{$(now_s) - $t0:.1f}')")
  if grep -q mission_complete "$work/fly.err"; then break; fi  # landing: the mission is over
  echo "$t,$(rss_kb "$fly_pid"),$(rss_kb "$sitl_pid")" >> "$work/rss.csv"
  if ! kill -0 "$sitl_pid" 2>/dev/null; then sitl_died=1; break; fi
  if /usr/bin/python3 -c "import sys; sys.exit(0 if $t > $deadline else 1)"; then
    echo "fly still flying after ${deadline} s"; exit 1
  fi
  sleep 5
done
[ "$sitl_died" -eq 0 ] || { echo "sitl died mid-flight"; tail -20 "$work/sitl.err"; exit 1; }
rc=0
wait "$fly_pid" || rc=$?
[ "$rc" -eq 0 ] || { echo "fly exited $rc"; tail -30 "$work/fly.err"; exit 1; }
kill -0 "$sitl_pid" 2>/dev/null || { echo "sitl died"; tail -20 "$work/sitl.err"; exit 1; }
kill -TERM "$sitl_pid"
for ((i = 0; i < 100; i++)); do kill -0 "$sitl_pid" 2>/dev/null || break; sleep 0.05; done
wait "$sitl_pid" || { echo "sitl exited non-zero on SIGTERM"; tail -20 "$work/sitl.err"; exit 1; }

/usr/bin/python3 - "$work" "$duration" "${#rt[@]}" <<'PY'
import csv, json, sys
w, duration, rt = sys.argv[1], float(sys.argv[2]), sys.argv[3] != "0"
s = json.load(open(f"{w}/fly/summary.json"))
imp = next(json.loads(l) for l in open(f"{w}/sitl_events.jsonl") if '"link_impairment"' in l)
rows = [(float(r["t_s"]), int(r["fly_rss_kb"]), int(r["sitl_rss_kb"])) for r in csv.DictReader(open(f"{w}/rss.csv"))]
t, link, out, inc, g = s["fly"]["loop_timing"], s["fly"]["link"], imp["outgoing"], imp["incoming"], imp["garbage"]
first = next(r for r in rows if r[0] >= min(60.0, duration / 2))
last = rows[-1]
growth_kb = last[1] - first[1]
# Without mlockall: the pre-reserved log's pages are touched as rows are written (292 B a row).
expected_kb = 0.0 if rt else (last[0] - first[0]) * 200 * 292 / 1024
rel = (growth_kb - expected_kb) / first[1]
miss = t["deadline_misses"] / t["cycles"]
report = {
    "minutes_soaked": round(duration / 60, 2), "scheduling": "SCHED_FIFO 50 + mlockall" if rt else "SCHED_OTHER",
    "rss_kb_1min": first[1], "rss_kb_end": last[1], "rss_growth_pct": round(100 * growth_kb / first[1], 2),
    "rss_growth_expected_kb": round(expected_kb), "rss_samples": len(rows),
    "sitl_rss_kb_1min": first[2], "sitl_rss_kb_end": last[2],
    "outgoing": out, "incoming": inc, "garbage": g,
    "cycles": t["cycles"], "deadline_misses": t["deadline_misses"], "miss_pct": round(100 * miss, 4),
    "jitter_p99_us": t["jitter_p99_us"], "jitter_max_us": t["jitter_max_us"], "work_p99_us": t["work_p99_us"],
    "failsafes": [f["event"] for f in s["fly"]["failsafes"]],
    "state_timeouts": [round(e["t"], 3) for e in s["fly"]["events"] if e["event"] == "state_timeout"],
    "rms_ez_per_minute": [round(p["rms_ez"], 4) for p in s["phases"]], "fly_link": link,
}
json.dump(report, open(f"{w}/soak_report.json", "w"), indent=2)
print(json.dumps(report, indent=2))
print(f"soak: {duration / 60:.1f} min; fly RSS {first[1]} kB at {first[0]:.0f} s -> {last[1]} kB at {last[0]:.0f} s "
      f"({100 * growth_kb / first[1]:+.2f} %); deadline misses {t['deadline_misses']} of {t['cycles']} ({100 * miss:.3f} %); "
      f"sitl dropped {out['dropped']} + {inc['dropped']} of {out['offered']} + {inc['offered']}, garbage {g['sent']}")
assert s["complete"] is True and s["fly"]["failed"] is False, s["fly"]
# The bad link (and a host that stalls a process for ~0.1 s now and then) may make a state 100 ms
# old: fly hovers until the next one (the specified failsafe). It must recover each time, quickly;
# nothing must escalate (no blind land, geofence, pilot loss).
ev = s["fly"]["events"]
assert set(report["failsafes"]) <= {"state_timeout"}, report["failsafes"]
for i, e in enumerate(ev):
    if e["event"] == "state_timeout":
        back = next(x for x in ev[i + 1:] if x["event"] == "state_recovered")
        assert back["mono_s"] - e["mono_s"] < 0.5, (e, back)
events = [e["event"] for e in s["fly"]["events"]]
assert "mission_complete" in events and "landed" in events, events
assert out["overflow"] == 0 and inc["overflow"] == 0, (out, inc)
assert len(rows) >= duration / 5 * 0.8, len(rows)
assert abs(rel) <= 0.05, f"RSS {first[1]} kB -> {last[1]} kB (expected growth {expected_kb:.0f} kB)"
assert miss < 0.001, t
PY
echo "soak: ok"
