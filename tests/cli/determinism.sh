#!/usr/bin/env bash
# Determinism across the board: the same inputs give byte-identical outputs, whatever
# the number of jobs or shards. `run`, `paper` and `compare` with --no-timing (the only wall-clock
# figures are in summary.json's timing block); `sweep`'s files carry no timing. With Debian's
# matplotlib, the PNG figures of `paper` and `compare` are compared too.
#   determinism.sh SUPERTWIST_BINARY WORK_DIR
set -uo pipefail
cli=$1
W=$2
rm -rf "$W" && mkdir -p "$W"
fail=0
figures=(--no-figures)
if /usr/bin/python3 -c 'import matplotlib' 2> /dev/null; then figures=(); fi

same_tree() {  # what dirA dirB: every file, byte for byte, and the same file names
  local what=$1 a=$2 b=$3
  local la lb
  la=$(cd "$a" && find . -type f | sort)
  lb=$(cd "$b" && find . -type f | sort)
  if [ "$la" != "$lb" ]; then
    echo "FAIL $what: different files: $(diff <(echo "$la") <(echo "$lb") | head -5 | tr '\n' ' ')"; fail=1; return
  fi
  local f n=0
  while read -r f; do
    n=$((n + 1))
    cmp -s "$a/$f" "$b/$f" || { echo "FAIL $what: $f differs"; fail=1; }
  done <<< "$la"
  local png; png=$(grep -c '\.png$' <<< "$la")
  echo "$what: $n files identical ($png PNG)"
}

cat > "$W/s.yaml" <<'EOF'
name: det
duration: 20
phases: [[0, 5], [5, 15], [15, 20]]
fault: {type: effectiveness, shape: gradual, magnitude: 0.1, start: 5, end: 15, ramp: 4}
compensation: {off: 10}
motor_faults: [{motor: 2, dk: 0.2, start: 8, end: 12}]
EOF

# run: twice, and again from its own resolved scenario.yaml.
"$cli" run "$W/s.yaml" --out "$W/run1" -q --no-timing && "$cli" run "$W/s.yaml" --out "$W/run2" -q --no-timing &&
  "$cli" run "$W/run1/scenario.yaml" --out "$W/run3" -q --no-timing || { echo "FAIL run"; fail=1; }
same_tree "run (twice)" "$W/run1" "$W/run2"
same_tree "run (from its scenario.yaml)" "$W/run1" "$W/run3"
# Figures of one run, drawn twice.
if [ ${#figures[@]} -eq 0 ]; then
  "$cli" plot "$W/run1" -q && "$cli" plot "$W/run2" -q || { echo "FAIL plot"; fail=1; }
  same_tree "plot (run figures)" "$W/run1/figures" "$W/run2/figures"
fi

# paper: 1 job against 2.
"$cli" paper --out "$W/paper1" -q --no-timing --jobs 1 "${figures[@]}" &&
  "$cli" paper --out "$W/paper2" -q --no-timing --jobs 2 "${figures[@]}" || { echo "FAIL paper"; fail=1; }
same_tree "paper (--jobs 1 vs 2)" "$W/paper1" "$W/paper2"

# compare: every controller on one scenario, 1 job against 2.
"$cli" compare "$W/s.yaml" --out "$W/cmp1" -q --no-timing --jobs 1 "${figures[@]}" &&
  "$cli" compare "$W/s.yaml" --out "$W/cmp2" -q --no-timing --jobs 2 "${figures[@]}" || { echo "FAIL compare"; fail=1; }
same_tree "compare (--jobs 1 vs 2)" "$W/cmp1" "$W/cmp2"

# sweep: 1 job, 2 jobs, and two shards gathered by a last run.
cat > "$W/c.yaml" <<'EOF'
name: det_campaign
base: s.yaml
runs: 10
seed: 5
parameters:
  vehicle.mass: {uniform: [0.75, 0.85]}
  model.c_lift: {normal: [1.2, 0.1]}
  fault.type: {choice: [additive, effectiveness]}
  sensors.latency: {grid: [0.0, 0.02]}
EOF
"$cli" sweep "$W/c.yaml" --out "$W/sw1" -q --jobs 1 && "$cli" sweep "$W/c.yaml" --out "$W/sw2" -q --jobs 2 &&
  "$cli" sweep "$W/c.yaml" --out "$W/sw3" -q --shard 1/2 && "$cli" sweep "$W/c.yaml" --out "$W/sw3" -q --shard 0/2 --jobs 1 &&
  "$cli" sweep "$W/c.yaml" --out "$W/sw3" -q || { echo "FAIL sweep"; fail=1; }
same_tree "sweep (--jobs 1 vs 2)" "$W/sw1" "$W/sw2"
same_tree "sweep (--jobs 1 vs shards 1/2 + 0/2)" "$W/sw1" "$W/sw3"

[ $fail -eq 0 ] && echo "determinism: ok"
exit $fail
