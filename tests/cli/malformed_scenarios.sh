#!/usr/bin/env bash
# Malformed scenarios through the CLI: each must fail with exit code 2, a one-line message naming
# the file (and line and key where there is one), no stack trace, and nothing written.
set -uo pipefail
cli=$1
work=$2
rm -rf "$work" && mkdir -p "$work"
fail=0
check() {  # name, expected-substring, file-content (or "@missing" / "@dir" / "@binary" / "@unreadable")
  local name=$1 expect=$2 content=$3 file="$work/$1.yaml" out="$work/out_$1"
  case "$content" in
    @missing) file="$work/does_not_exist.yaml" ;;
    @dir) mkdir -p "$work/$name.yaml" ;;
    @binary) head -c 512 /dev/urandom > "$file"; printf '\0' >> "$file" ;;
    @unreadable) echo "duration: 10" > "$file"; chmod 000 "$file" ;;
    *) printf '%s' "$content" > "$file" ;;
  esac
  local msg rc
  msg=$("$cli" run "$file" --out "$out" 2>&1 >/dev/null); rc=$?
  if [ "$content" = "@unreadable" ] && [ "$(id -u)" = 0 ]; then
    # root reads mode-000 files; the case is still exercised for non-root users
    rm -rf "$out"; return
  fi
  if [ $rc -ne 2 ]; then echo "FAIL $name: exit $rc (want 2): $msg"; fail=1; fi
  if ! grep -qF -- "$expect" <<<"$msg"; then echo "FAIL $name: message lacks '$expect': $msg"; fail=1; fi
  if [ "$(printf '%s\n' "$msg" | wc -l)" -ne 1 ]; then echo "FAIL $name: not one line: $msg"; fail=1; fi
  if [ -e "$out" ]; then echo "FAIL $name: output written to $out"; fail=1; fi
}
check unknown_key       "unknown_key.yaml:1:1: durration: unknown key" $'durration: 60\n'
check negative_mass     "negative_mass.yaml:2:9: vehicle.mass: -0.8 is out of range (allowed [0.001, 1000] kg)" $'vehicle:\n  mass: -0.8\n'
check wrong_type        "wrong_type.yaml:1:17: vehicle.mass: 'heavy' is not a number" $'vehicle: {mass: heavy}\n'
check non_finite        "observer.alpha: '.nan' is not finite" $'observer: {alpha: .nan}\n'
check zero_rate         "rates.controller: 0 is out of range" $'rates: {controller: 0}\n'
check rate_not_divisor  "rates.controller: 300 Hz does not divide the physics rate 1000 Hz" $'rates: {controller: 300}\n'
check phase_outside     "phases[1]: [15, 30] must satisfy 0 <= t0 < t1 <= duration (20 s)" $'duration: 20\nphases: [[0, 15], [15, 30]]\n'
check bad_choice        "fault.type: 'explosive' is not one of: none, additive, effectiveness" $'fault: {type: explosive}\n'
check dk_range          "fault.magnitude: 1.5 is out of range (allowed [0, 1])" $'fault: {type: effectiveness, magnitude: 1.5}\n'
check conflict          "stc.d1: give either d1 (Remark 1) or k1 and k2, not both" $'stc: {d1: [0.1, 0.1, 0.05], k1: [1, 1, 1]}\n'
check not_yaml          "not valid YAML" $'fault: {type: additive\n'
check empty             "the scenario is empty" ''
check list_top          "(top level): must be a mapping" $'- a\n- b\n'
check too_heavy         "cannot lift the weight" $'vehicle: {mass: 3.0}\n'
check missing           "does_not_exist.yaml: cannot open the scenario file" @missing
check directory         "directory.yaml: is a directory, not a scenario file" @dir
check binary            "is not a text file" @binary
check unreadable        "cannot open" @unreadable
# Bad options are bad input too.
msg=$("$cli" run 2>&1); rc=$?
[ $rc -eq 2 ] || { echo "FAIL no-args: exit $rc"; fail=1; }
msg=$("$cli" run "$work/x.yaml" 2>&1); rc=$?
[ $rc -eq 2 ] && grep -q -- "--out" <<<"$msg" || { echo "FAIL missing --out: exit $rc: $msg"; fail=1; }
[ $fail -eq 0 ] && echo "malformed scenarios: ok"
exit $fail
