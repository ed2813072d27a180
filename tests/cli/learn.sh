#!/usr/bin/env bash
# `supertwist replay` and `calibrate` end to end: the PX4 sample flight replayed (hover thrust
# within 0.01 of PX4's estimator, both observer designs, the same bytes twice, its figure), every
# sample log either replayed or refused with exit 2, one line and nothing written, a corrupt log
# refused, and a simulated flight with motors 20 % weaker than the scenario says calibrated from
# its own log.csv to the plant's hover thrust, the fragment then accepted by `run`.
#   learn.sh SUPERTWIST_BINARY WORK_DIR FLIGHT_ULG ULOG_DATA_DIR
# FLIGHT_ULG is the shipped flight (examples/logs/px4_sitl_hover.ulg); ULOG_DATA_DIR holds the
# other sample logs (the refusals are skipped when it is absent).
set -uo pipefail
cli=$1
W=$2
flight=$3
data=$4
rm -rf "$W" && mkdir -p "$W"
fail=0
py=/usr/bin/python3
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }
json() { "$py" -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }
# refused CASE EXPECT ARGS...: exit 2, one stderr line containing EXPECT, nothing written to --out
refused() {
  local case=$1 expect=$2
  shift 2
  "$cli" "$@" > "$W/$case.out" 2> "$W/$case.err"
  local rc=$?
  [ $rc -eq 2 ] || bad "$case: exit $rc, expected 2 ($(cat "$W/$case.err"))"
  [ "$(wc -l < "$W/$case.err")" -eq 1 ] || bad "$case: expected one error line: $(cat "$W/$case.err")"
  grep -q -- "$expect" "$W/$case.err" || bad "$case: error does not say '$expect': $(cat "$W/$case.err")"
  [ ! -e "$W/$case" ] || bad "$case: something was written: $(ls -a "$W/$case")"
  [ $fail -eq 0 ] && ok "$case refused: $(cat "$W/$case.err")"
}

if [ -f "$flight" ]; then
  for design in paper adaptive; do
    "$cli" replay "$flight" --out "$W/replay_$design" --observer $design -q --no-figures ||
      bad "replay ($design) failed"
    est=$(json "$W/replay_$design/summary.json" 'd["hover_thrust"]["estimate"]')
    px4=$(json "$W/replay_$design/summary.json" 'd["hover_thrust"]["px4"]')
    "$py" -c "import sys; e,p=float(sys.argv[1]),float(sys.argv[2]); sys.exit(0 if abs(e-p)<=0.01 and abs(p-0.49)<0.01 else 1)" "$est" "$px4" ||
      bad "replay ($design): hover thrust $est against PX4's $px4 (expected within 0.01)"
    ok "replay ($design): hover thrust $est, PX4 $px4"
  done
  # The same bytes twice.
  "$cli" replay "$flight" --out "$W/replay_again" --observer paper -q --no-figures
  for f in log.csv summary.json; do
    cmp -s "$W/replay_paper/$f" "$W/replay_again/$f" || bad "replay: $f differs between two runs"
  done
  # Its figure, where matplotlib is installed.
  if "$py" -c 'import matplotlib' 2> /dev/null; then
    "$cli" replay "$flight" --out "$W/replay_fig" -q || bad "replay with figures failed"
    [ -s "$W/replay_fig/figures/replay.png" ] || bad "no figures/replay.png"
  fi
  # calibrate writes the fragment, refuses to replace it without --force.
  "$cli" calibrate "$flight" --out "$W/px4_hover.yaml" -q || bad "calibrate failed"
  grep -q '^  hover: 0\.4[89]' "$W/px4_hover.yaml" || bad "fragment: $(cat "$W/px4_hover.yaml")"
  grep -q "PX4's hover thrust estimator over the window: 0\.49" "$W/px4_hover.yaml" ||
    bad "fragment does not quote PX4's estimate: $(cat "$W/px4_hover.yaml")"
  cp "$W/px4_hover.yaml" "$W/keep.yaml"
  "$cli" calibrate "$flight" --out "$W/px4_hover.yaml" -q 2> "$W/exists.err"
  [ $? -eq 2 ] && grep -q "exists" "$W/exists.err" || bad "calibrate replaced an existing file: $(cat "$W/exists.err")"
  cmp -s "$W/px4_hover.yaml" "$W/keep.yaml" || bad "the existing fragment was changed"

  # The other sample logs hold no flight; a corrupt and a cut log.
  if [ -f "$data/sample.ulg" ]; then
    refused bench "vehicle_land_detected" replay "$data/sample.ulg" --out "$W/bench"
    refused ground "never reports the vehicle airborne" \
      replay "$data/sample_logging_tagged_and_default_params.ulg" --out "$W/ground"
  else
    echo "skipped the logs without a flight: $data absent"
  fi
  head -c 5000 "$flight" > "$W/cut.ulg"  # cut inside the definitions
  refused cut "cut.ulg: offset" replay "$W/cut.ulg" --out "$W/cut"
  head -c $(($(stat -c %s "$flight") / 2)) "$flight" > "$W/half.ulg"  # cut before the takeoff
  refused half "never reports the vehicle airborne" replay "$W/half.ulg" --out "$W/half" -q
  { head -c 4000 "$flight"; head -c 3000 /dev/zero; tail -c +7001 "$flight"; } > "$W/corrupt.ulg"
  "$cli" replay "$W/corrupt.ulg" --out "$W/corrupt" -q --no-figures 2> "$W/corrupt.err"
  rc=$?
  if [ $rc -eq 0 ]; then
    bad "a corrupt log was replayed"
  else
    [ $rc -eq 2 ] || bad "corrupt log: exit $rc, expected 2: $(cat "$W/corrupt.err")"
    grep -q "offset" "$W/corrupt.err" || bad "corrupt log: the error names no offset: $(cat "$W/corrupt.err")"
    [ ! -e "$W/corrupt" ] || bad "corrupt log: something was written"
  fi
else
  bad "no flight log at $flight"
fi
refused missing "no such file" replay "$W/nothing.ulg" --out "$W/missing"

# A simulated flight, motors 20 % weaker than thrust.hover says (true hover 0.80 g / (4 * 5.6)).
cat > "$W/weak.yaml" <<'YAML'
name: weak_motors
duration: 12
phases: [[0, 12]]
vehicle: {motor_max_thrust: 5.6}
thrust: {hover: 0.2803}
YAML
"$cli" run "$W/weak.yaml" --out "$W/weak" -q --no-timing || bad "the weak-motor flight failed"
"$cli" calibrate "$W/weak/log.csv" --out "$W/weak_hover.yaml" -q || bad "calibrate on log.csv failed"
hover=$(sed -n 's/^  hover: //p' "$W/weak_hover.yaml")
"$py" -c "import sys; h=float(sys.argv[1]); t=0.8*9.81/(4*5.6); sys.exit(0 if abs(h/t-1)<=0.01 else 1)" "$hover" ||
  bad "calibrated hover thrust $hover, the plant's is 0.3504 (expected within 1 %)"
ok "log.csv calibrated: hover thrust $hover (plant 0.3504)"
# The fragment's thrust section replaces the scenario's: `run` accepts it.
{ grep -v '^thrust:' "$W/weak.yaml"; cat "$W/weak_hover.yaml"; } > "$W/weak_calibrated.yaml"
"$cli" run "$W/weak_calibrated.yaml" --out "$W/weak_calibrated" -q --no-timing || bad "run refused the calibrated scenario"
# A log.csv alone (no scenario.yaml beside it) is refused.
mkdir -p "$W/alone" && cp "$W/weak/log.csv" "$W/alone/"
refused alone_csv "no scenario.yaml beside it" replay "$W/alone/log.csv" --out "$W/alone_csv"

[ $fail -eq 0 ] && echo "replay and calibrate: ok"
exit $fail
