#!/usr/bin/env bash
# `supertwist identify` end to end: a simulated figure-eight whose plant is not the default gives
# the plant's hover thrust, C_L and C_D (the log.csv state is the true state, without sensor
# noise), and the fragment merged into a scenario flies with `supertwist run` (its commented
# vehicle: section too); a hover cannot give lift and drag: exit 2, one line, nothing written
# (an older fragment left as it was), and --only hover gives the hover thrust; bad logs are
# refused in one line; the shipped PX4 hop refuses lift and drag and gives the hover thrust 0.49.
#   identify.sh SUPERTWIST_BINARY WORK_DIR PX4_HOP_ULOG
set -uo pipefail
cli=$1
W=$2
hop=$3
rm -rf "$W" && mkdir -p "$W"
fail=0
check() {  # description, command...
  local what=$1
  shift
  if ! "$@"; then
    echo "FAIL: $what"
    fail=1
  fi
}
# refused DESCRIPTION EXPECTED_TEXT ARGS...: exit 2, one line on stderr naming the problem, nothing
# on stdout, $W/out.yaml not created.
refused() {
  local what=$1 text=$2
  shift 2
  rm -f "$W/out.yaml"
  "$cli" identify "$@" --out "$W/out.yaml" > "$W/stdout" 2> "$W/stderr"
  local rc=$?
  check "$what: exit 2 (got $rc)" test $rc -eq 2
  check "$what: one line on stderr" test "$(wc -l < "$W/stderr")" -eq 1
  check "$what: stderr names the problem ($text)" grep -qF -- "$text" "$W/stderr"
  check "$what: nothing on stdout" test ! -s "$W/stdout"
  check "$what: nothing written" test ! -e "$W/out.yaml"
  if ls -A "$W" | grep -q '\.tmp'; then echo "FAIL: $what: temporary left"; fail=1; fi
}

# ---- A figure-eight: heavier vehicle, weaker motors, other coefficients, hover misconfigured ----
cat > "$W/eight.yaml" <<'YAML'
name: eight
duration: 30
vehicle: {mass: 0.85, motor_max_thrust: 6.5, c_lift: 1.0, c_drag: 0.06}
model: {mass: 0.85, c_lift: 1.0, c_drag: 0.06}
thrust: {hover: 0.30}
trajectory: {type: lemniscate, half_width: 1.5, period: 10, center: [0, 0, 1.5]}
fault: {type: none}
phases: [[0, 30]]
YAML
"$cli" run "$W/eight.yaml" --out "$W/eight" --quiet || { echo "FAIL: run eight"; exit 1; }
"$cli" identify "$W/eight/log.csv" --out "$W/eight_id.yaml" > "$W/eight.out" 2> "$W/eight.err"
rc=$?
check "identify eight: exit 0 (got $rc)" test $rc -eq 0
check "identify eight: nothing on stderr" test ! -s "$W/eight.err"
check "identify eight: summary names the hover thrust" grep -qE '^  hover thrust  0\.32[0-9]* ± ' "$W/eight.out"
check "identify eight: summary says what the log was normalised with" \
  grep -qF "the log's thrust normalised with 0.3 (thrust.hover)" "$W/eight.out"
/usr/bin/python3 - "$W/eight_id.yaml" <<'PY' || fail=1
import re, sys
text = open(sys.argv[1]).read()
def value(section, key):
    m = re.search(r"^%s:\n(?:  .*\n)*?  %s: ([-0-9.e]+)$" % (section, key), text, re.M)
    assert m, (section, key, text)
    return float(m.group(1))
hover, cl, cd, mass = value("thrust", "hover"), value("model", "c_lift"), value("model", "c_drag"), value("model", "mass")
plant_hover = 0.85 * 9.81 / (4 * 6.5)
ok = True
for name, got, want, tol in (("hover", hover, plant_hover, 0.01), ("c_lift", cl, 1.0, 0.05),
                             ("c_drag", cd, 0.06, 0.05), ("mass", mass, 0.85, 1e-12)):
    if abs(got - want) > tol * want:
        print("FAIL: identify eight: %s %.5g, the plant's %.5g (tolerance %g %%)" % (name, got, want, 100 * tol))
        ok = False
for comment in ("# hover ", "windows of 0.25 s", "residual RMS", "condition number", "(95 %)",
                "#   motor_max_thrust: ", "#   motor_time_constant: 0.025"):
    if comment not in text:
        print("FAIL: identify eight: the fragment lacks %r" % comment)
        ok = False
print("identify eight: hover %.4f (plant %.4f), c_lift %.4g (1.0), c_drag %.4g (0.06)" % (hover, plant_hover, cl, cd))
sys.exit(0 if ok else 1)
PY

# The fragment merged into a copy of a scenario: `supertwist run` accepts it, and so it does with
# the commented vehicle: section switched on.
{ cat "$W/eight.yaml" | grep -vE '^(vehicle|model|thrust):'; cat "$W/eight_id.yaml"; } > "$W/merged.yaml"
"$cli" run "$W/merged.yaml" --out "$W/merged" --quiet
rc=$?
check "the merged fragment runs (exit $rc)" test $rc -eq 0
sed -e 's/^# vehicle:$/vehicle:/' -e 's/^#   /  /' "$W/merged.yaml" > "$W/merged_vehicle.yaml"
check "the vehicle: section is switched on" grep -q '^vehicle:$' "$W/merged_vehicle.yaml"
"$cli" run "$W/merged_vehicle.yaml" --out "$W/merged_vehicle" --quiet
rc=$?
check "the merged fragment with its vehicle runs (exit $rc)" test $rc -eq 0

# ---- A hover: no lift and drag; --only hover ----
printf 'name: still\nduration: 15\ntrajectory: {type: hover, position: [0, 0, 1.5]}\nfault: {type: none}\nphases: [[0, 15]]\n' > "$W/still.yaml"
"$cli" run "$W/still.yaml" --out "$W/still" --quiet || { echo "FAIL: run still"; exit 1; }
refused "a hover" "C_L and C_D are not identifiable from this log: it has no horizontal manoeuvre (max horizontal speed 0" "$W/still/log.csv"
echo "an older fragment" > "$W/old.yaml"
"$cli" identify "$W/still/log.csv" --out "$W/old.yaml" --force > /dev/null 2>&1
check "a refused identify leaves an older fragment as it was" test "$(cat "$W/old.yaml")" = "an older fragment"
"$cli" identify "$W/still/log.csv" --only hover --out "$W/old.yaml" > /dev/null 2> "$W/stderr"
rc=$?
check "an existing fragment without --force: exit 2 (got $rc)" test $rc -eq 2
check "an existing fragment without --force: says so" grep -qF 'old.yaml: exists (give --force to replace it)' "$W/stderr"
check "an existing fragment without --force: left as it was" test "$(cat "$W/old.yaml")" = "an older fragment"
"$cli" identify "$W/still/log.csv" --only hover --out "$W/old.yaml" --force > /dev/null 2>&1
check "--force replaces it" grep -qx '  hover: 0.2803' "$W/old.yaml"
"$cli" identify "$W/still/log.csv" --out "$W/still_id.yaml" --only hover > "$W/still.out" 2>&1
rc=$?
check "a hover, --only hover: exit 0 (got $rc)" test $rc -eq 0
check "a hover, --only hover: the plant's 0.2803" grep -qx '  hover: 0.2803' "$W/still_id.yaml"
check "a hover, --only hover: no model section" bash -c "! grep -q '^model:' '$W/still_id.yaml'"
check "a hover, --only hover: says lift and drag were not fitted" grep -qF 'c_lift, c_drag not fitted (--only hover)' "$W/still.out"

# ---- Bad logs ----
refused "a missing log" "no_such.csv: no such file" "$W/no_such.csv"
mkdir -p "$W/lonely" && cp "$W/still/log.csv" "$W/lonely/log.csv"
refused "a log.csv without its scenario" "not a ULog, and no scenario.yaml beside it" "$W/lonely/log.csv"
mkdir -p "$W/cut" && cp "$W/still/scenario.yaml" "$W/cut/" && printf 't,x,y\n0,0,0\n' > "$W/cut/log.csv"
refused "a log.csv without the thrust column" "no column z" "$W/cut/log.csv"
head -c 300 "$W/still/log.csv" > "$W/cut/log.csv"
refused "a cut log.csv" "values, the header has" "$W/cut/log.csv"
head -1 "$W/still/log.csv" > "$W/cut/log.csv"
refused "a header-only log.csv" "no rows after the header" "$W/cut/log.csv"
head -40 "$W/still/log.csv" > "$W/cut/log.csv"
refused "a short flight" "too little usable flight" "$W/cut/log.csv"
printf 'vehicle: {mass: -1}\n' > "$W/bad_scenario.yaml"
refused "a scenario that is not one" "vehicle.mass" "$W/still/log.csv" --scenario "$W/bad_scenario.yaml"
head -c 2000 /dev/urandom > "$W/noise.ulg"
refused "a file that is neither a ULog nor a log.csv" "noise.ulg: not a ULog" "$W/noise.ulg"
{ printf 'ULog\001\0225'; head -c 100 /dev/urandom; } > "$W/cut.ulg"
refused "a ULog cut in its header" "cut.ulg" "$W/cut.ulg"

# ---- The shipped PX4 hop ----
refused "the PX4 hop" "it has no horizontal manoeuvre (max horizontal speed 0.03 m/s" "$hop"
"$cli" identify "$hop" --only hover --out "$W/hop.yaml" > "$W/hop.out" 2>&1
rc=$?
check "the PX4 hop, --only hover: exit 0 (got $rc)" test $rc -eq 0
check "the PX4 hop, --only hover: 0.48-0.50" grep -qE '^  hover: 0\.(48|49)[0-9]*$' "$W/hop.yaml"
check "the PX4 hop: MPC_THR_HOVER named" grep -qF '(MPC_THR_HOVER)' "$W/hop.yaml"
check "the PX4 hop: lift and drag zero for an unknown vehicle" grep -qF 'taken as 0, 0' "$W/hop.out"

[ $fail -eq 0 ] && echo "identify: all checks passed"
exit $fail
