#!/usr/bin/env bash
# Runs every libFuzzer target of BUILD_DIR for SECONDS each (`make fuzz`, CI), starting from the
# committed seed corpora in fuzz/corpus/<target> (never modified: new inputs go to
# BUILD_DIR/fuzz-corpus/<target>). Prints executions per target; fails if a target finds
# anything (the crashing input is kept in BUILD_DIR/fuzz-artifacts/).
#   fuzz/run.sh BUILD_DIR SECONDS
set -uo pipefail
build=${1:?usage: run.sh BUILD_DIR SECONDS}
seconds=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
targets=(fuzz_mavlink_parser fuzz_mavlink_frames fuzz_scenario fuzz_controller_step fuzz_ulog_parser)
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
mkdir -p "$build/fuzz-artifacts"
status=0
summary=()
for t in "${targets[@]}"; do
  bin="$build/fuzz/$t"
  if [ ! -x "$bin" ]; then echo "fuzz: $bin missing (build with make fuzz)" >&2; exit 2; fi
  seeds="$here/corpus/${t#fuzz_}"
  work="$build/fuzz-corpus/$t"
  mkdir -p "$work"
  extra=()
  [ -f "$here/${t#fuzz_}.dict" ] && extra+=("-dict=$here/${t#fuzz_}.dict")
  log="$build/fuzz-$t.log"
  echo "fuzz: $t for ${seconds} s"
  "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
         -artifact_prefix="$build/fuzz-artifacts/$t-" "${extra[@]}" "$work" "$seeds" > "$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n1)
  if [ $rc -ne 0 ]; then
    status=1
    summary+=("$(printf '%-22s FAILED (exit %d), see %s' "$t" "$rc" "$log")")
    grep -m5 -E 'ERROR|runtime error|property violated|deadly signal|uncaught' "$log" >&2
  else
    summary+=("$(printf '%-22s %12s execs  %8s/s  %s  corpus %s' "$t" "${execs:-?}" "${rate:-?}" "${cov:-}" \
                        "$(ls "$work" | wc -l)")")
  fi
done
echo "fuzz results (${seconds} s each):"
printf '  %s\n' "${summary[@]}"
exit $status
