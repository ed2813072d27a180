#!/usr/bin/env bash
# `supertwist sweep`: results are identical row for row whatever the number of jobs, the
# lock-step width, shards or MPI ranks; a re-run resumes (skips finished runs); a different campaign in the same directory
# is refused, but the same campaign with more runs flies only the new ones and with fewer keeps
# the other runs' files; base: is found relative to the campaign file; `--run I` flies run I
# alone with the full results of `supertwist run`. Usage: sweep.sh CLI WORKDIR [mpirun]
set -euo pipefail
cli=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")  # absolute: some steps run from another folder
work=$2
mpirun=${3:-}
rm -rf "$work" && mkdir -p "$work"
cat > "$work/campaign.yaml" <<'YAML'
name: small
scenario: {duration: 20, fault: {type: additive, start: 5, end: 16}, compensation: {off: 12},
           phases: [[0, 5], [5, 12], [12, 16], [16, 20]]}
runs: 24
seed: 11
parameters:
  vehicle.mass: {uniform: [0.76, 0.84]}
  model.c_drag: {normal: [0.04, 0.01]}
  fault.type: {choice: [additive, effectiveness]}
  sensors.latency: {grid: [0.0, 0.02]}
YAML
"$cli" sweep "$work/campaign.yaml" --out "$work/j1" --jobs 1 -q
"$cli" sweep "$work/campaign.yaml" --out "$work/j2" --jobs 2 -q
cmp "$work/j1/runs.csv" "$work/j2/runs.csv"
cmp "$work/j1/aggregate.csv" "$work/j2/aggregate.csv"
[ "$(($(wc -l < "$work/j1/runs.csv") - 1))" -eq 24 ] || { echo "expected 24 rows"; exit 1; }
# In lock-step or one at a time, at any width: the same bytes.
for lockstep in 1 3 8; do
  "$cli" sweep "$work/campaign.yaml" --out "$work/l$lockstep" --jobs 2 --lockstep "$lockstep" -q
  cmp "$work/j1/runs.csv" "$work/l$lockstep/runs.csv"
  cmp "$work/j1/aggregate.csv" "$work/l$lockstep/aggregate.csv"
done
rc=0
"$cli" sweep "$work/campaign.yaml" --out "$work/l0" --lockstep 0 -q 2> "$work/err" || rc=$?
[ $rc -ne 0 ] && grep -q "lockstep" "$work/err" && [ ! -e "$work/l0/runs.csv" ] ||
  { echo "--lockstep 0: rc $rc"; cat "$work/err"; exit 1; }
# Shards, then a plain run that only gathers.
"$cli" sweep "$work/campaign.yaml" --out "$work/sh" --shard 0/3 -q
"$cli" sweep "$work/campaign.yaml" --out "$work/sh" --shard 2/3 -q
[ ! -e "$work/sh/runs.csv" ] || { echo "runs.csv written before all shards finished"; exit 1; }
"$cli" sweep "$work/campaign.yaml" --out "$work/sh" --shard 1/3 -q
cmp "$work/j1/runs.csv" "$work/sh/runs.csv"
# Resume: delete some finished runs; a re-run flies exactly those again, same bytes.
rm "$work/j2/runs/3.csv" "$work/j2/runs/17.csv" "$work/j2/runs.csv"
msg=$("$cli" sweep "$work/campaign.yaml" --out "$work/j2" --jobs 2 2>&1 >/dev/null)
grep -q "2 to fly here (22 already done)" <<<"$msg" || { echo "resume did not skip: $msg"; exit 1; }
cmp "$work/j1/runs.csv" "$work/j2/runs.csv"
# Another campaign in the same directory is refused (exit 2, nothing overwritten).
sed 's/seed: 11/seed: 12/' "$work/campaign.yaml" > "$work/other.yaml"
set +e
"$cli" sweep "$work/other.yaml" --out "$work/j1" -q 2>"$work/err"; rc=$?
set -e
[ $rc -eq 2 ] && grep -q "holds results of a different campaign" "$work/err" || { echo "other campaign: rc $rc"; cat "$work/err"; exit 1; }
cmp "$work/j1/runs.csv" "$work/j2/runs.csv"
# Growing: the same campaign with runs: 4, then 6, in one directory flies exactly the 2 new
# runs and gives the runs.csv of a fresh 6-run campaign, byte for byte.
sed 's/runs: 24/runs: 4/' "$work/campaign.yaml" > "$work/c4.yaml"
sed 's/runs: 24/runs: 6/' "$work/campaign.yaml" > "$work/c6.yaml"
"$cli" sweep "$work/c4.yaml" --out "$work/grow" -q
msg=$("$cli" sweep "$work/c6.yaml" --out "$work/grow" 2>&1 >/dev/null)
grep -q "campaign small: 6 runs; 2 to fly here (4 already done)" <<<"$msg" || { echo "growing: $msg"; exit 1; }
grep -q "^2 runs flown" <<<"$msg" || { echo "growing flew other than 2 runs: $msg"; exit 1; }
"$cli" sweep "$work/c6.yaml" --out "$work/fresh6" -q
cmp "$work/grow/runs.csv" "$work/fresh6/runs.csv"
cmp "$work/grow/aggregate.csv" "$work/fresh6/aggregate.csv"
cmp "$work/grow/runs.csv" <(head -n 7 "$work/j1/runs.csv")  # run i is the same in the 24-run campaign
# Shrinking back to 4: runs.csv over runs 0-3, runs 4 and 5 kept in runs/ and said so.
out=$("$cli" sweep "$work/c4.yaml" --out "$work/grow" 2>/dev/null)
grep -q "2 finished runs beyond that (4-5) are kept in $work/grow/runs/, left out, not deleted" <<<"$out" ||
  { echo "shrinking: $out"; exit 1; }
cmp "$work/grow/runs.csv" <(head -n 5 "$work/j1/runs.csv")
[ -s "$work/grow/runs/4.csv" ] && [ -s "$work/grow/runs/5.csv" ] || { echo "shrinking deleted run files"; exit 1; }
# Any other change is refused, naming the difference: a distribution, the seed, the base
# scenario's content (a base file, found relative to the campaign file's folder from any
# working directory).
refused() {  # campaign file, expected text
  local rc
  set +e
  (cd / && "$cli" sweep "$1" --out "$work/based" -q) 2>"$work/err"; rc=$?
  set -e
  [ $rc -eq 2 ] && grep -qF -- "$2" "$work/err" || { echo "not refused ($1, rc $rc):"; cat "$work/err"; exit 1; }
}
mkdir -p "$work/tree/campaigns" "$work/tree/scenarios"
printf 'duration: 8\nfault: {type: additive, magnitude: 0.5, start: 2, end: 6}\nphases: [[0, 2], [2, 6], [6, 8]]\n' \
  > "$work/tree/scenarios/b.yaml"
printf 'name: based\nbase: ../scenarios/b.yaml\nruns: 3\nseed: 4\nparameters:\n  vehicle.mass: {uniform: [0.78, 0.82]}\n' \
  > "$work/tree/campaigns/c.yaml"
(cd / && "$cli" sweep "$work/tree/campaigns/c.yaml" --out "$work/based" -q)
sed 's/0.78, 0.82/0.78, 0.83/' "$work/tree/campaigns/c.yaml" > "$work/tree/campaigns/dist.yaml"
refused "$work/tree/campaigns/dist.yaml" "in parameters, $work/based/campaign.txt has 'vehicle.mass: uniform [0.78, 0.82]', the campaign file 'vehicle.mass: uniform [0.78, 0.83]'"
sed 's/seed: 4/seed: 5/' "$work/tree/campaigns/c.yaml" > "$work/tree/campaigns/seed.yaml"
refused "$work/tree/campaigns/seed.yaml" "has 'seed: 4', the campaign file 'seed: 5'"
sed -i 's/magnitude: 0.5/magnitude: 0.6/' "$work/tree/scenarios/b.yaml"
refused "$work/tree/campaigns/c.yaml" "in the base scenario, $work/based/campaign.txt has 'magnitude: 0.5', the campaign file 'magnitude: 0.6'"
printf 'base: b.yaml\nruns: 2\n' > "$work/tree/campaigns/nobase.yaml"
refused "$work/tree/campaigns/nobase.yaml" "base: 'b.yaml' not found (relative to the campaign file's folder $work/tree/campaigns)"
[ ! -e "$work/based/runs/3.csv" ] || { echo "a refused campaign wrote runs"; exit 1; }
# --run I: run I alone, exactly as in the campaign: its summary's metrics are run I's row of
# runs.csv, and `supertwist run` of its scenario.yaml reproduces its log byte for byte.
for i in 1 5; do
  # exit 3 when run i crashed, as `supertwist run` gives it
  rc=0; "$cli" sweep "$work/c6.yaml" --run $i --out "$work/run$i" --no-timing -q || rc=$?
  [ $rc -eq 0 ] || [ $rc -eq 3 ] || { echo "--run $i: exit $rc"; exit 1; }
  [ -s "$work/run$i/log.csv" ] && [ -s "$work/run$i/summary.json" ] && [ -s "$work/run$i/scenario.yaml" ] ||
    { echo "--run $i: missing results"; exit 1; }
  /usr/bin/python3 - "$work/fresh6/runs.csv" "$work/run$i" $i <<'PY'
import csv, json, math, sys
rows = list(csv.reader(open(sys.argv[1])))
head, row = rows[0], rows[1 + int(sys.argv[3])]
assert row[0] == sys.argv[3], row[0]
s = json.load(open(sys.argv[2] + "/summary.json"))
k = head.index("landed") + 1
got = {}
log = list(csv.DictReader(open(sys.argv[2] + "/log.csv")))
want = [max(math.sqrt(float(r["ex"]) ** 2 + float(r["ey"]) ** 2 + float(r["ez"]) ** 2) for r in log)]
for p in s["phases"]:
    want += [p["rms_ez"], p["rms_e"], p["max_abs_ez"]]
want += [s["observer"]["convergence_time"], s["observer"]["rms_error_ratio"]]
# n/a (an observer that did not converge) is empty in runs.csv, null or negative in summary.json
have = [float(x) if x else None for x in row[k:k + len(want)]]
want = [None if w is None or w < 0 else w for w in want]
assert head[k] == "max_abs_e" and head[k + len(want) - 1] == "observer_rms_error_ratio", head
assert have == want, (have, want)
print(f"run {sys.argv[3]}: {len(want)} metrics equal runs.csv ({sum(w is None for w in want)} n/a)")
PY
  rc2=0; "$cli" run "$work/run$i/scenario.yaml" --out "$work/rerun$i" --no-timing -q || rc2=$?
  [ $rc2 -eq $rc ] || { echo "run of run $i's scenario: exit $rc2, sweep --run gave $rc"; exit 1; }
  cmp "$work/run$i/log.csv" "$work/rerun$i/log.csv"
  cmp "$work/run$i/summary.json" "$work/rerun$i/summary.json"
  "$cli" sweep "$work/c6.yaml" --run $i --print-scenario | cmp - "$work/run$i/scenario.yaml"
done
grep -q "^seed: $(sed -n 7p "$work/fresh6/runs.csv" | cut -d, -f2)\$" "$work/run5/scenario.yaml" || { echo "--run 5: not run 5's seed"; exit 1; }
set +e
"$cli" sweep "$work/c6.yaml" --run 6 --out "$work/run6" 2>"$work/err"; rc=$?
set -e
[ $rc -eq 2 ] && grep -q -- "--run: 6 is not a run of $work/c6.yaml (it has runs 0-5)" "$work/err" && [ ! -e "$work/run6" ] ||
  { echo "--run 6: rc $rc"; cat "$work/err"; exit 1; }
# Bad shard option.
set +e
"$cli" sweep "$work/campaign.yaml" --out "$work/x" --shard 3/3 2>/dev/null; rc=$?
set -e
[ $rc -eq 2 ] || { echo "bad shard accepted"; exit 1; }
# MPI: two ranks, one result set identical to the single-process one.
if [ -n "$mpirun" ]; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 \
    "$mpirun" -n 2 "$cli" sweep "$work/campaign.yaml" --out "$work/mpi" 2>"$work/mpi.err" >/dev/null
  grep -q "x 2 MPI ranks" "$work/mpi.err" || { echo "not run on 2 MPI ranks:"; cat "$work/mpi.err"; exit 1; }
  cmp "$work/j1/runs.csv" "$work/mpi/runs.csv"
  cmp "$work/j1/aggregate.csv" "$work/mpi/aggregate.csv"
  echo "mpi: identical"
fi
echo "sweep: ok"
