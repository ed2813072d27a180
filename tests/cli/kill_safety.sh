#!/usr/bin/env bash
# Data safety under SIGKILL: real `run` and `sweep` processes killed at random moments.
#   kill_safety.sh SUPERTWIST_BINARY WORK_DIR [RUN_TRIALS] [SWEEP_TRIALS]
# run: the output directory holds a complete earlier result of another scenario; a new run into it
#   is killed after a random delay. Afterwards either summary.json is absent (no result), or the
#   three files are, byte for byte, all the earlier result or all the new one (reference runs with
#   --no-timing). Anything else present must be a temporary `.NAME.tmp.PID`. Re-running then gives
#   the new result and leaves no temporaries (stale ones of dead PIDs are removed).
# sweep: a campaign killed at random moments, resumed each time: DIR/runs/ holds only complete
#   per-run files equal to the reference rows (or temporaries); runs.csv/aggregate.* are absent or
#   equal to the reference; the final resume gives the reference bytes and no temporaries.
set -uo pipefail
cli=$1
W=$2
run_trials=${3:-30}
sweep_trials=${4:-15}
rm -rf "$W" && mkdir -p "$W"
fail=0
RANDOM=8  # reproducible delays

cat > "$W/old.yaml" <<'EOF'
name: old
duration: 30
phases: [[0, 15], [15, 30]]
seed: 11
EOF
cat > "$W/new.yaml" <<'EOF'
name: new
duration: 60
fault: {type: additive, magnitude: 1.0, start: 15, end: 45}
seed: 12
EOF
files=(log.csv scenario.yaml summary.json)
"$cli" run "$W/old.yaml" --out "$W/ref_old" -q --no-timing || { echo "FAIL: reference run (old)"; exit 1; }
start=$(date +%s%N)
"$cli" run "$W/new.yaml" --out "$W/ref_new" -q --no-timing || { echo "FAIL: reference run (new)"; exit 1; }
run_ms=$((($(date +%s%N) - start) / 1000000 + 1))

same_set() {  # dir ref -> 0 if the three files equal ref's
  local f
  for f in "${files[@]}"; do cmp -s "$1/$f" "$2/$f" || return 1; done
}
only_temporaries() {  # dir allowed-names... -> prints intruders
  local d=$1 e; shift
  for e in "$d"/* "$d"/.[!.]*; do
    [ -e "$e" ] || continue
    local b; b=$(basename "$e")
    local ok=0 n
    for n in "$@"; do [ "$b" = "$n" ] && ok=1; done
    [[ $b =~ ^\..+\.tmp\.[0-9]+$ ]] && ok=1
    [ "$b" = .supertwist.lock ] && ok=1  # the output directory's lock (empty, always there)
    [ $ok = 1 ] || echo "$b"
  done
}

# ---- run ----
outcomes_none=0 outcomes_old=0 outcomes_new=0 debris_seen=0
for ((t = 0; t < run_trials; t++)); do
  d="$W/run_$t"
  mkdir -p "$d" && cp "$W/ref_old/"* "$d/"
  delay_ms=$((RANDOM % (run_ms + run_ms / 5 + 1)))
  "$cli" run "$W/new.yaml" --out "$d" -q --no-timing > /dev/null 2>&1 &
  pid=$!
  sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
  kill -KILL $pid 2> /dev/null
  wait $pid 2> /dev/null
  if [ ! -e "$d/summary.json" ]; then
    outcomes_none=$((outcomes_none + 1))
  elif same_set "$d" "$W/ref_old"; then
    outcomes_old=$((outcomes_old + 1))
  elif same_set "$d" "$W/ref_new"; then
    outcomes_new=$((outcomes_new + 1))
  else
    echo "FAIL run trial $t (kill after $delay_ms ms): summary.json present but the set is neither the old nor the new result"
    ls -la "$d"; fail=1
  fi
  intruders=$(only_temporaries "$d" "${files[@]}")
  [ -z "$intruders" ] || { echo "FAIL run trial $t: unexpected files: $intruders"; fail=1; }
  ls -a "$d" | grep -q '\.tmp\.' && debris_seen=$((debris_seen + 1))
  # Re-run: the new result, no temporaries (a killed writer's are removed).
  "$cli" run "$W/new.yaml" --out "$d" -q --no-timing > /dev/null 2>&1 || { echo "FAIL run trial $t: re-run failed"; fail=1; }
  same_set "$d" "$W/ref_new" || { echo "FAIL run trial $t: re-run does not give the new result"; fail=1; }
  if ls -a "$d" | grep -q '\.tmp\.'; then echo "FAIL run trial $t: temporaries left after the re-run: $(ls -a "$d")"; fail=1; fi
  rm -rf "$d"
done
echo "run: $run_trials kills (flight takes ~$run_ms ms): $outcomes_none left no result, $outcomes_old the earlier result," \
     "$outcomes_new the complete new one; $debris_seen left temporaries, all removed by the re-run"

# ---- sweep ----
cat > "$W/campaign.yaml" <<'EOF'
name: kill_safety
scenario: {duration: 30, phases: [[0, 10], [10, 30]], fault: {type: additive, start: 5, end: 25}}
runs: 40
seed: 3
parameters:
  vehicle.mass: {uniform: [0.76, 0.84]}
  fault.magnitude: {uniform: [0.5, 1.0]}
EOF
start=$(date +%s%N)
"$cli" sweep "$W/campaign.yaml" --out "$W/ref_sweep" -q --jobs 2 > /dev/null || { echo "FAIL: reference sweep"; exit 1; }
sweep_ms=$((($(date +%s%N) - start) / 1000000 + 1))
sd="$W/sweep"
kills=0
for ((t = 0; t < sweep_trials; t++)); do
  [ $((t % 3)) -eq 0 ] && rm -rf "$sd"  # a fresh campaign now and then, else resume the last one
  delay_ms=$((RANDOM % (sweep_ms + 1)))
  "$cli" sweep "$W/campaign.yaml" --out "$sd" -q --jobs 2 > /dev/null 2>&1 &
  pid=$!
  sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
  kill -KILL $pid 2> /dev/null && kills=$((kills + 1))
  wait $pid 2> /dev/null
  [ -d "$sd" ] || continue
  for f in runs.csv aggregate.csv aggregate.md; do
    if [ -e "$sd/$f" ] && ! cmp -s "$sd/$f" "$W/ref_sweep/$f"; then
      echo "FAIL sweep trial $t: $f present but not the complete result"; fail=1
    fi
  done
  if [ -d "$sd/runs" ]; then
    for f in "$sd"/runs/*.csv; do
      [ -e "$f" ] || continue
      cmp -s "$f" "$W/ref_sweep/runs/$(basename "$f")" || { echo "FAIL sweep trial $t: runs/$(basename "$f") incomplete or wrong"; fail=1; }
    done
    intruders=$(only_temporaries "$sd/runs" $(cd "$W/ref_sweep/runs" && ls))
    [ -z "$intruders" ] || { echo "FAIL sweep trial $t: unexpected files in runs/: $intruders"; fail=1; }
  fi
  intruders=$(only_temporaries "$sd" runs campaign.txt runs.csv aggregate.csv aggregate.md)
  [ -z "$intruders" ] || { echo "FAIL sweep trial $t: unexpected files: $intruders"; fail=1; }
done
"$cli" sweep "$W/campaign.yaml" --out "$sd" -q --jobs 2 > /dev/null 2>&1 || { echo "FAIL sweep: final resume failed"; fail=1; }
for f in runs.csv aggregate.csv aggregate.md; do
  cmp -s "$sd/$f" "$W/ref_sweep/$f" || { echo "FAIL sweep: resumed $f differs from the uninterrupted one"; fail=1; }
done
if find "$sd" -name '.*.tmp.*' | grep -q .; then
  echo "FAIL sweep: temporaries left after the final resume: $(find "$sd" -name '.*.tmp.*')"; fail=1
fi
echo "sweep: $kills kills of a 40-run campaign (~$sweep_ms ms uninterrupted), resumed each time: identical final results"
[ $fail -eq 0 ] && echo "kill safety: ok"
exit $fail
