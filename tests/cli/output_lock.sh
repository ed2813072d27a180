#!/usr/bin/env bash
# Two commands writing one output directory at once, as real concurrent processes: the second is
# refused (exit 2, one line naming the directory) and the first's results are whole and its own,
# byte for byte what it writes alone. Shards of one campaign may share a directory at once.
#   output_lock.sh SUPERTWIST_BINARY WORK_DIR
set -uo pipefail
cli=$1
W=$2
rm -rf "$W" && mkdir -p "$W"
fail=0
say_fail() { echo "FAIL $*"; fail=1; }

# Waits until DIR's lock is held by someone (flock -n fails), at most 10 s.
wait_locked() {
  local lock=$1/.supertwist.lock
  for _ in $(seq 1 1000); do
    if [ -e "$lock" ] && ! flock -n "$lock" true 2> /dev/null; then return 0; fi
    sleep 0.01
  done
  return 1
}
# Expects exit 2 and one line on stderr containing $2 from the command after --.
refused() {
  local name=$1 expect=$2 err="$W/$1.err" rc
  shift 3
  "$cli" "$@" > /dev/null 2> "$err"; rc=$?
  [ $rc -eq 2 ] || say_fail "$name: exit $rc (want 2): $(cat "$err")"
  grep -qF -- "$expect" "$err" || say_fail "$name: message lacks '$expect': $(cat "$err")"
  [ "$(wc -l < "$err")" -eq 1 ] || say_fail "$name: $(wc -l < "$err") lines on stderr"
}

# A few seconds of flight (6000 s simulated, a log row every 200 steps: longer than the 2 s a
# sweep waits for a campaign being prepared), and a short one.
printf 'name: long_a\nduration: 6000\nphases: [[0, 6000]]\nlog: {decimation: 200}\n' > "$W/a.yaml"
printf 'name: short_b\nduration: 2\nphases: [[0, 2]]\n' > "$W/b.yaml"
"$cli" run "$W/a.yaml" --out "$W/ref_a" -q --no-timing || say_fail "setup: run a alone"
campaign() {  # name seed runs -> $W/NAME.yaml
  printf 'name: %s\nscenario: {duration: 30, phases: [[0, 30]]}\nruns: %s\nseed: %s\nparameters:\n  vehicle.mass: {uniform: [0.75, 0.85]}\n' "$1" "$3" "$2" > "$W/$1.yaml"
}
campaign c1 1 150  # some 4 s on one thread
campaign c2 2 150
campaign r1 1 10   # for the races
campaign r2 2 10

# ---- two runs into one --out ----
"$cli" run "$W/a.yaml" --out "$W/runs" -q --no-timing & a=$!
wait_locked "$W/runs" || say_fail "run a never held its directory"
refused run_vs_run "$W/runs: is being written by another supertwist process" -- \
  run "$W/b.yaml" --out "$W/runs" -q --no-timing
wait $a || say_fail "run a: exit $? beside a refused second run"
for f in log.csv scenario.yaml summary.json; do
  cmp -s "$W/ref_a/$f" "$W/runs/$f" || say_fail "run_vs_run: $f is not run a's alone"
done
# Once the first is done, the directory is free again.
"$cli" run "$W/b.yaml" --out "$W/runs" -q --no-timing || say_fail "run b after run a: exit $?"
grep -q '"scenario": "short_b"' "$W/runs/summary.json" || say_fail "run b after run a: not b's summary"

# ---- two different campaigns into one empty directory ----
"$cli" sweep "$W/c1.yaml" --out "$W/ref_c1" -q -j 1 > /dev/null || say_fail "setup: c1 alone"
"$cli" sweep "$W/c1.yaml" --out "$W/camp" -q -j 1 > /dev/null & c=$!
wait_locked "$W/camp" || say_fail "campaign c1 never held its directory"
refused campaign_vs_campaign "holds results of a different campaign" -- \
  sweep "$W/c2.yaml" --out "$W/camp" -q -j 1
refused run_vs_campaign "$W/camp: is being written by another supertwist process" -- \
  run "$W/b.yaml" --out "$W/camp" -q
wait $c || say_fail "campaign c1: exit $? beside a refused second campaign"
cmp -s "$W/ref_c1/runs.csv" "$W/camp/runs.csv" || say_fail "campaign_vs_campaign: runs.csv is not c1's alone"
[ "$(ls "$W/camp/runs" | wc -l)" -eq 150 ] || say_fail "campaign_vs_campaign: $(ls "$W/camp/runs" | wc -l) run files (want 150)"

# Started at the same instant, five times: one campaign wins the directory, never a mix.
"$cli" sweep "$W/r1.yaml" --out "$W/ref_r1" -q -j 1 > /dev/null || say_fail "setup: r1 alone"
"$cli" sweep "$W/r2.yaml" --out "$W/ref_r2" -q -j 1 > /dev/null || say_fail "setup: r2 alone"
for t in 1 2 3 4 5; do
  d="$W/race$t"
  "$cli" sweep "$W/r1.yaml" --out "$d" -q -j 1 > /dev/null 2> "$d.e1" & p1=$!
  "$cli" sweep "$W/r2.yaml" --out "$d" -q -j 1 > /dev/null 2> "$d.e2" & p2=$!
  wait $p1; r1=$?
  wait $p2; r2=$?
  if [ $r1 -eq 0 ] && [ $r2 -eq 2 ]; then win=r1
  elif [ $r1 -eq 2 ] && [ $r2 -eq 0 ]; then win=r2
  else say_fail "race $t: exits $r1 and $r2 (want one 0, one 2): $(cat "$d.e1" "$d.e2")"; continue; fi
  cmp -s "$W/ref_$win/runs.csv" "$d/runs.csv" || say_fail "race $t: runs.csv is not $win's alone"
  grep -q "^name: $win$" "$d/campaign.txt" || say_fail "race $t: campaign.txt is not $win's"
done

# ---- shards of one campaign share a directory at once ----
"$cli" sweep "$W/r1.yaml" --out "$W/shards" -q -j 1 --shard 0/2 > /dev/null & s0=$!
"$cli" sweep "$W/r1.yaml" --out "$W/shards" -q -j 1 --shard 1/2 > /dev/null & s1=$!
wait $s0 || say_fail "shard 0/2: exit $?"
wait $s1 || say_fail "shard 1/2: exit $?"
"$cli" sweep "$W/r1.yaml" --out "$W/shards" -q -j 1 > /dev/null || say_fail "gathering shards: exit $?"
cmp -s "$W/ref_r1/runs.csv" "$W/shards/runs.csv" || say_fail "shards: runs.csv differs from one process's"

# ---- a plot waits for no writer: it is refused while one writes ----
"$cli" run "$W/a.yaml" --out "$W/plotted" -q --no-timing & a=$!
wait_locked "$W/plotted" || say_fail "run a never held its directory (plot)"
refused plot_vs_run "$W/plotted: is being written by another supertwist process" -- plot "$W/plotted"
wait $a || say_fail "run a beside a refused plot: exit $?"
[ -e "$W/plotted/figures" ] && say_fail "plot_vs_run: figures written"

# ---- every writer honours the lock: held here by flock(1), the same flock(2) lock, for longer
# than the 2 s a sweep waits for a campaign being prepared ----
mkdir -p "$W/held"
flock -x "$W/held/.supertwist.lock" sleep 60 & holder=$!
wait_locked "$W/held" || say_fail "flock(1) never held $W/held"
busy="$W/held: is being written by another supertwist process"
refused held_run "$busy" -- run "$W/b.yaml" --out "$W/held" -q
refused held_paper "$busy" -- paper --out "$W/held" -q --no-figures
refused held_compare "$busy" -- compare "$W/b.yaml" --out "$W/held" -q --no-figures
refused held_sweep "$busy" -- sweep "$W/r1.yaml" --out "$W/held" -q
refused held_sweep_run "$busy" -- sweep "$W/r1.yaml" --run 0 --out "$W/held" -q
if "$cli" fly --help > /dev/null 2>&1; then
  refused held_fly "$busy" -- fly --connect udp://127.0.0.1:9 --scenario "$W/b.yaml" --out "$W/held" -q
fi
kill "$holder" 2> /dev/null; wait "$holder" 2> /dev/null
left=$(cd "$W/held" && ls -A)
[ "$left" = .supertwist.lock ] || say_fail "held: files written into a held directory: $left"

[ $fail -eq 0 ] && echo "output lock: ok"
exit $fail
