#!/usr/bin/env bash
# What a user reads: a crashed `run` says so (exit 3, "CRASHED at ... hit the ground (z = ...)",
# phases after it "not flown", summary.json's crash object, the log's last row at the crash);
# `compare` and `sweep` count crashes and still exit 0; `compare --no-logs`; `paper` headings;
# observe-demo's abrupt/gradual figures; every subcommand's --help shows readable types and
# defaults, and the exit statuses.
#   honest_output.sh SUPERTWIST_BINARY WORK_DIR
set -uo pipefail
cli=$1
W=$2
rm -rf "$W" && mkdir -p "$W"
fail=0
check() {  # description, command...: the command must succeed
  local what=$1
  shift
  if ! "$@"; then
    echo "FAIL: $what"
    fail=1
  fi
}

# ---- a crash: half of the thrust lost at 15 s ----
cat > "$W/half.yaml" <<'YAML'
name: half_effectiveness
duration: 30
fault: {type: effectiveness, magnitude: 0.5, start: 15, end: 25}
compensation: {on: 0, off: 30}
phases: [[0, 15], [15, 20], [20, 25], [25, 30]]
YAML
"$cli" run "$W/half.yaml" --out "$W/half" --no-timing > "$W/half.out" 2> "$W/half.err"
rc=$?
check "crashed run exits 3 (got $rc)" test $rc -eq 3
check "crash line" grep -qE '^half_effectiveness: [0-9]+ rows, CRASHED at 15\.[0-9]{2} s: hit the ground at [0-9.]+ m/s, tilted [0-9]+ deg \(z = -0\.[0-9]{3} m, vz = -[0-9.]+ m/s\)$' "$W/half.out"
check "phases after the crash are 'not flown'" test "$(grep -c 'not flown' "$W/half.out")" -eq 2
check "no '0.0000 from 0 samples'" bash -c "! grep -q 'from 0 samples' '$W/half.out'"
check "crash on stderr too" grep -q "CRASHED at 15" "$W/half.err"
check "results written" test -s "$W/half/summary.json" -a -s "$W/half/log.csv"
/usr/bin/python3 - "$W/half" <<'PY' || fail=1
import csv, json, sys
d = sys.argv[1]
s = json.load(open(f"{d}/summary.json"))
assert s["status"] == "crashed" and s["complete"] is False and s["crashed"] is True, s
c = s["crash"]
assert set(c) == {"time", "reason", "z", "vz", "impact_speed", "tilt_deg"}, c
assert c["reason"] == "hit the ground" and 15.0 < c["time"] < 17.0 and -0.01 < c["z"] < 0 and c["vz"] < -1, c
assert c["impact_speed"] == -c["vz"] and 0 <= c["tilt_deg"] < 30, c
assert s["status"] != "landed" and s["landing"] is None, s
assert "crash_time" not in s and "crash_reason" not in s, s
assert [p["samples"] for p in s["phases"]][2:] == [0, 0] and s["phases"][2]["rms_ez"] is None, s["phases"]
o = s["observer"]
assert o["converged"] is False and o["convergence_time"] is None and o["rms_error"] is None, o
assert o["faults"][0]["onset"] == "abrupt" and o["rms_error_whole_window"] > 0, o
rows = list(csv.DictReader(open(f"{d}/log.csv")))
last = rows[-1]
assert float(last["t"]) == c["time"] and float(last["z"]) == c["z"], (last["t"], last["z"], c)
assert all(float(r["z"]) >= 0 for r in rows[:-1]), "a row below the ground before the crash"
PY

# ---- a completed run exits 0 ----
cat > "$W/ok.yaml" <<'YAML'
name: ok
duration: 20
fault: {type: additive, magnitude: 1.0, start: 5, end: 16}
compensation: {on: 0, off: 12}
phases: [[0, 5], [5, 12], [12, 16], [16, 20]]
YAML
"$cli" run "$W/ok.yaml" --out "$W/ok" -q; rc=$?
check "completed run exits 0 (got $rc)" test $rc -eq 0

# ---- compare: crashes are results (exit 0), counted; header names the controllers; --no-logs ----
"$cli" compare "$W/half.yaml" "$W/ok.yaml" --controllers stc-sto,cascaded-pid --no-logs --out "$W/cmp" \
  --no-timing > "$W/cmp.out" 2> "$W/cmp.err"
rc=$?
check "compare with crashes exits 0 (got $rc)" test $rc -eq 0
check "compare header names the controllers" grep -q '^stc-sto and cascaded-pid on the same flights' "$W/cmp.out"
check "compare does not say 'Every controller'" bash -c "! grep -q 'Every controller' '$W/cmp.out' '$W/cmp/comparison.md'"
check "compare counts the crashes" grep -qE '^\*\*[12] of 4 flights crashed:\*\* half_effectiveness/stc-sto at 15\.[0-9]{2} s' "$W/cmp.out"
check "compare crash count on stderr" grep -qE 'supertwist compare: [12] of 4 flights crashed' "$W/cmp.err"
check "--no-logs: no log.csv" test -z "$(find "$W/cmp" -name log.csv)"
check "--no-logs: summaries written" test -s "$W/cmp/ok/stc-sto/summary.json" -a -s "$W/cmp/comparison.csv"
check "--no-logs: figures not drawn, and said so" grep -q "figures: not drawn (they are drawn from the logs" "$W/cmp.out"

# ---- sweep: crashed and diverged counted once each, exit 0 ----
cat > "$W/c.yaml" <<'YAML'
name: mix
scenario: {duration: 20, fault: {type: effectiveness, start: 5, end: 15}, compensation: {off: 20},
           phases: [[0, 5], [5, 15], [15, 20]]}
runs: 4
seed: 3
parameters:
  fault.magnitude: {grid: [0.1, 0.5]}
YAML
"$cli" sweep "$W/c.yaml" --out "$W/sw" --jobs 2 > "$W/sw.out" 2> "$W/sw.err"
rc=$?
check "sweep with crashes exits 0 (got $rc)" test $rc -eq 0
check "sweep: crashed and diverged-without-crashing apart" grep -q '4 runs: 2 crashed, 0 diverged without crashing (max |e| > 2 m)' "$W/sw/aggregate.md"
check "sweep: crash count printed" grep -q '^2 of 4 runs CRASHED, 0 more diverged without crashing' "$W/sw.out"
check "sweep: no double count" bash -c "! grep -q 'diverged (crashed or' '$W/sw.out'"
# A crashed run's phases after the crash were not flown: empty cells, not zeros; its observer did
# not converge (0), and the 5 s after the fault's onset and removal were not flown either (empty);
# it flew until the crash (flight_time), no alarm detection, no false alarm, no failsafe, and hit the
# ground at touchdown_speed.
check "sweep: phases not flown are empty" grep -qE '^1,[0-9]+,0\.5,1,1,1,0,[0-9.]+(,[0-9.e-]+){6},,,,,,0,,,[0-9.]+,,0,,[0-9.]+,$' "$W/sw/runs.csv"
check "sweep: a metric without values is n/a, not 0" grep -q '^| convergence_time | n/a | n/a | n/a | n/a | 0 | 4 |$' "$W/sw/aggregate.md"

# ---- paper: headings ----
"$cli" paper --out "$W/paper" --no-figures --no-timing > "$W/paper.out" 2> "$W/paper.err"
rc=$?
check "paper exits 0 when nothing crashed (got $rc)" test $rc -eq 0
check "paper: no empty 'figures:' header with --no-figures" bash -c "! grep -q '^figures:' '$W/paper.out'"
check "paper: says what is checked" grep -q "^Reproduction checks (the paper's claims, measured):" "$W/paper.out"
check "paper: the paper design's unconverged estimate is a measurement saying 'not converged'" \
  grep -qE '^MEAS paper +abrupt_additive +observer convergence after the abrupt fault <= 1.5 s +not converged <= 1.5000$' "$W/paper.out"
check "paper: a measurement says why on the next line" \
  grep -qE '^ +\(a measurement: the 1 cm/s velocity noise' "$W/paper.out"
check "paper: the adaptive observer's checks are printed" \
  grep -qE '^(PASS|FAIL) adaptive +abrupt_additive +observer convergence after the abrupt fault <= 0.5 s' "$W/paper.out"
check "paper: ends with the adaptive table" \
  bash -c "tail -n 9 '$W/paper.out' | head -n 1 | grep -q '^RMS altitude error e_z \[m\] per phase with the adaptive observer'"
check "paper: gradual convergence is n/a" grep -q 'convergence: n/a (gradual onset: tracked from the start)' "$W/paper.out"
check "paper: no 'convergence 0.000 s'" bash -c "! grep -q 'convergence 0.000' '$W/paper.out' '$W/paper/report.md'"

# ---- observe-demo: abrupt converges, gradual has no convergence time ----
"$cli" observe-demo > "$W/demo.out"; rc=$?
check "observe-demo exits 0 (got $rc)" test $rc -eq 0
check "observe-demo abrupt" grep -qE '^abrupt +\(ramp +0\.10 s, 8\.00 N/s > beta\): converged in 1\.[0-9]{3} s' "$W/demo.out"
check "observe-demo gradual" grep -qE '^gradual \(ramp +1\.60 s, 0\.50 N/s <= beta\): convergence n/a \(gradual onset: tracked from the start\); error from the onset: RMS' "$W/demo.out"

# ---- --help: readable types, defaults, exit statuses ----
"$cli" --help > "$W/help_top.txt"
check "top-level help has the exit statuses" grep -q '^  3  run, paper, sweep --run: a simulated flight crashed' "$W/help_top.txt"
"$cli" run --help > "$W/help_run.txt"
check "run --help has the exit statuses" grep -q '^Exit status:' "$W/help_run.txt"
for sub in run paper compare sweep plot observe-demo fly sitl identify; do
  "$cli" $sub --help > "$W/help_$sub.txt" 2>&1 || { echo "FAIL: $sub --help exits non-zero"; fail=1; }
  if grep -nE 'FLOAT|UINT|:INT|INT:| in \[[-0-9.e+]+ - ' "$W/help_$sub.txt"; then
    echo "FAIL: $sub --help shows CLI11's raw types"
    fail=1
  fi
done
check "sweep --jobs shows its default" grep -qE -- '--jobs N=0 ' "$W/help_sweep.txt"
check "observe-demo --help shows its defaults" grep -qE -- '--duration SECONDS=30 .*5 to 3600' "$W/help_observe-demo.txt"
check "observe-demo --help: --velocity-noise default" grep -qE -- '--velocity-noise M/S=0 ' "$W/help_observe-demo.txt"

[ $fail -eq 0 ] && echo "honest output: ok"
exit $fail
