#!/usr/bin/env bash
# Runs every libFuzzer target of BUILD_DIR for SECONDS each (`make fuzz`, CI), as many at once as
# the machine has cores (FUZZ_JOBS), starting from the committed seed corpora in
# fuzz/corpus/<target> (never modified: new inputs go to BUILD_DIR/fuzz-corpus/<target>). Prints
# executions per target; fails if a target finds anything (the crashing input is kept in
# BUILD_DIR/fuzz-artifacts/).
#   fuzz/run.sh BUILD_DIR SECONDS
set -uo pipefail
build=${1:?usage: run.sh BUILD_DIR SECONDS}
seconds=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
targets=(fuzz_mavlink_parser fuzz_mavlink_frames fuzz_scenario fuzz_controller_step fuzz_ulog_parser)
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
mkdir -p "$build/fuzz-artifacts"
# libFuzzer runs on one core: as many targets at once as the machine has cores (FUZZ_JOBS).
jobs=${FUZZ_JOBS:-$(nproc)}

run_one() {  # run_one TARGET: its log in $build/fuzz-TARGET.log, its exit status in .rc
  local t=$1 bin="$build/fuzz/$1" seeds="$here/corpus/${1#fuzz_}" work="$build/fuzz-corpus/$1"
  local extra=()
  mkdir -p "$work"
  [ -f "$here/${t#fuzz_}.dict" ] && extra+=("-dict=$here/${t#fuzz_}.dict")
  "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
         -artifact_prefix="$build/fuzz-artifacts/$t-" "${extra[@]}" "$work" "$seeds" > "$build/fuzz-$t.log" 2>&1
  echo $? > "$build/fuzz-$t.rc"
}

for t in "${targets[@]}"; do
  if [ ! -x "$build/fuzz/$t" ]; then echo "fuzz: $build/fuzz/$t missing (build with make fuzz)" >&2; exit 2; fi
done
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  echo "fuzz: $t for ${seconds} s"
  run_one "$t" &
done
wait

status=0
summary=()
for t in "${targets[@]}"; do
  log="$build/fuzz-$t.log"
  rc=$(cat "$build/fuzz-$t.rc" 2>/dev/null || echo 2)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n1)
  if [ "$rc" -ne 0 ]; then
    status=1
    summary+=("$(printf '%-22s FAILED (exit %d), see %s' "$t" "$rc" "$log")")
    grep -m5 -E 'ERROR|runtime error|property violated|deadly signal|uncaught|what\(\)' "$log" >&2
  else
    summary+=("$(printf '%-22s %12s execs  %8s/s  %s  corpus %s' "$t" "${execs:-?}" "${rate:-?}" "${cov:-}" \
                        "$(ls "$build/fuzz-corpus/$t" | wc -l)")")
  fi
done
echo "fuzz results (${seconds} s each, ${jobs} at a time):"
printf '  %s\n' "${summary[@]}"
exit $status
