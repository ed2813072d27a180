#!/usr/bin/env bash
# `supertwist sweep`: results are identical row for row whatever the number of jobs, shards or
# MPI ranks; a re-run resumes (skips finished runs); a different campaign in the same directory
# is refused. Usage: sweep.sh CLI WORKDIR [mpirun]
set -euo pipefail
cli=$1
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
