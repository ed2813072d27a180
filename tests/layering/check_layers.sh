#!/usr/bin/env bash
# The layering of the library, stated once (the table below) and checked: lib/supertwist has one
# folder per area, each folder one CMake target (supertwist::<area>), and an area may use only the
# areas below it in the data flow. For every source file of an area (tests included) each
# `#include "supertwist/<folder>/..."` must name the area itself or an area its row allows, and
# the supertwist:: libraries its CMakeLists.txt links must be allowed too. A folder with sources
# that has no row, a row without its folder, or a folder whose CMakeLists.txt does not declare its
# target is an error as well. One line per violation, exit 1 if there is any.
#
#   tests/layering/check_layers.sh [LIB_DIR]   LIB_DIR defaults to lib/supertwist of this checkout
#   tests/layering/check_layers.sh --self-test  proves the check fails on planted violations
set -uo pipefail

# area        folder (under lib/supertwist)   may use (besides itself)
TABLE='
math          math                             -
control       control                          math
reference     control/reference                control math
baselines     control/baselines                control math
fault         fault                            control math
sim           sim                              math
record        record                           math control
experiment    experiment                       math control reference baselines fault sim record
mavlink       mavlink                          math
ulog          ulog                             -
learn         learn                            math control record mavlink ulog
bridge        bridge                           math control reference baselines fault record mavlink
sitl          sitl                             math control baselines fault sim mavlink
'
# What an area's tests (its test/ folder) may use on top of its row.
TEST_EXTRA='
control       reference
baselines     reference
bridge        sitl experiment
sitl          experiment
learn         experiment
'
# Why: the controller tests fly reference trajectories; the bridge's test rig flies the bridge
# against the simulated vehicle on in-memory queues, turning the shipped scenario into a mission
# and a vehicle and comparing the flight with the same scenario run in-process; the vehicle's tests
# take it from the shipped scenario too; the identification's tests fly the simulator to know
# the plant the fit must find.

here=$(cd "$(dirname "$0")" && pwd)

if [ "${1:-}" = "--self-test" ]; then
  # Plant one violation of each kind in a scratch copy; every one must be reported.
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  cp -r "$here/../../lib/supertwist" "$work/supertwist"
  lib=$work/supertwist
  echo '#include "supertwist/control/measurement.hpp"' >> "$lib/sim/simulator.hpp"
  echo '#include "supertwist/experiment/scenario.hpp"' >> "$lib/record/log_csv.cpp"
  echo '#include "supertwist/sitl/sitl_vehicle.hpp"' >> "$lib/bridge/offboard_bridge.cpp"
  echo '#include "supertwist/bridge/offboard_bridge.hpp"' >> "$lib/sitl/test/sitl_vehicle_test.cpp"
  sed -i 's/PUBLIC_DEPS supertwist::math)/PUBLIC_DEPS supertwist::math supertwist::fault)/' "$lib/sim/CMakeLists.txt"
  mkdir -p "$lib/newarea" && echo 'int x;' > "$lib/newarea/new.cpp"
  out=$(bash "$0" "$lib" 2>&1)
  status=$?
  fail=0
  [ $status -eq 1 ] || { echo "self-test: exit status $status on planted violations (expected 1)"; fail=1; }
  for want in 'sim/simulator.hpp:.*sim includes supertwist/control/measurement.hpp' \
              'record/log_csv.cpp:.*record includes supertwist/experiment/scenario.hpp' \
              'bridge/offboard_bridge.cpp:.*bridge includes supertwist/sitl/sitl_vehicle.hpp' \
              'sitl/test/sitl_vehicle_test.cpp:.*sitl includes supertwist/bridge/offboard_bridge.hpp' \
              'sim/CMakeLists.txt: sim links supertwist::fault' \
              'newarea: .*no row'; do
    grep -q -- "$want" <<< "$out" || { echo "self-test: not reported: $want"; fail=1; }
  done
  [ $fail -eq 0 ] && echo "layering self-test: every planted violation reported ($(tail -1 <<< "$out"))"
  [ $fail -eq 0 ] || { echo "--- output of the check:"; echo "$out"; }
  exit $fail
fi

lib=${1:-$here/../../lib/supertwist}
lib=$(cd "$lib" && pwd)

declare -A folder_of allowed test_extra area_of_folder
while read -r area folder uses; do
  [ -n "$area" ] || continue
  folder_of[$area]=$folder
  area_of_folder[$folder]=$area
  allowed[$area]=" ${uses/-/} "
done <<< "$TABLE"
while read -r area uses; do
  [ -n "$area" ] || continue
  test_extra[$area]=" $uses "
done <<< "$TEST_EXTRA"

violations=0
report() { echo "$1"; violations=$((violations + 1)); }

# The area of a path relative to lib/supertwist: the longest table folder it lies in.
area_of() {
  local path=$1 best="" f
  for f in "${!area_of_folder[@]}"; do
    case "$path" in
      "$f"/*) [ ${#f} -gt ${#best} ] && best=$f ;;
    esac
  done
  [ -n "$best" ] && echo "${area_of_folder[$best]}"
}

# Every folder holding sources belongs to an area (directly, or as its test/ folder).
while IFS= read -r dir; do
  rel=${dir#"$lib"/}
  rel=${rel%/test}
  [ -n "${area_of_folder[$rel]:-}" ] || report "$rel: a folder with sources but no row in the layering table ($0)"
done < <(find "$lib" -mindepth 1 -type f \( -name '*.hpp' -o -name '*.cpp' -o -name '*.in' \) -printf '%h\n' | sort -u)

# Every area: its folder exists and its CMakeLists.txt declares its target and links only allowed areas.
for area in "${!folder_of[@]}"; do
  dir=$lib/${folder_of[$area]}
  cml=$dir/CMakeLists.txt
  if [ ! -f "$cml" ]; then
    report "${folder_of[$area]}: no CMakeLists.txt (area $area needs its own target)"
    continue
  fi
  grep -q "supertwist_add_library(supertwist_$area $area\b" "$cml" ||
    report "${folder_of[$area]}/CMakeLists.txt: does not declare supertwist_$area (supertwist::$area)"
  [ "$(grep -c 'supertwist_add_library(' "$cml")" -le 1 ] ||
    report "${folder_of[$area]}/CMakeLists.txt: declares more than one library (one folder, one target)"
  # The supertwist:: libraries of the library call (its PUBLIC_DEPS / PRIVATE_DEPS).
  deps=$(awk '/supertwist_add_library\(/,/\)/' "$cml" | grep -o 'supertwist::[a-z_]*' | sed 's/supertwist:://' | sort -u)
  for dep in $deps; do
    [ "$dep" = "$area" ] && continue
    case "${allowed[$area]}" in
      *" $dep "*) ;;
      *) uses=$(echo ${allowed[$area]})
         report "${folder_of[$area]}/CMakeLists.txt: $area links supertwist::$dep ($area may use: ${uses:-only itself})" ;;
    esac
  done
done

# Every include of every source file.
while IFS= read -r file; do
  rel=${file#"$lib"/}
  area=$(area_of "$rel")
  [ -n "$area" ] || continue  # reported above
  ok=${allowed[$area]}
  case "$rel" in */test/*) ok="$ok${test_extra[$area]:-}" ;; esac
  while IFS=: read -r line inc; do
    target=$(area_of "${inc#supertwist/}")
    if [ -z "$target" ]; then
      report "lib/supertwist/$rel:$line: $area includes $inc, which is in no area"
      continue
    fi
    [ "$target" = "$area" ] && continue
    case "$ok" in
      *" $target "*) ;;
      *) uses=$(echo $ok)
         report "lib/supertwist/$rel:$line: $area includes $inc ($area may use: ${uses:-only itself})" ;;
    esac
  done < <(grep -n -o '^[[:space:]]*#[[:space:]]*include[[:space:]]*"supertwist/[^"]*"' "$file" |
           sed -E 's/^([0-9]+):.*"(supertwist\/[^"]*)"/\1:\2/')
done < <(find "$lib" -type f \( -name '*.hpp' -o -name '*.cpp' -o -name '*.in' \) | sort)

if [ $violations -gt 0 ]; then
  echo "layering: $violations violation(s); the table is in tests/layering/check_layers.sh"
  exit 1
fi
echo "layering: clean ($(find "$lib" -type f \( -name '*.hpp' -o -name '*.cpp' \) | wc -l) files, ${#folder_of[@]} areas)"
