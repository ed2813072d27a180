#!/usr/bin/env bash
# `make lint`: clang-tidy (checks in .clang-tidy) and cppcheck over every library source of every
# area in lib/supertwist/ (found by path, so a new area is covered without editing this file; the
# areas' test/ folders excluded). Fails on any finding of either.
#   scripts/lint.sh BUILD_DIR JOBS
set -uo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-lint}
jobs=${2:-2}
for tool in clang-tidy-14 run-clang-tidy-14 cppcheck; do
  command -v "$tool" > /dev/null || { echo "lint: $tool missing (scripts/install-deps.sh lint)" >&2; exit 2; }
done
# A compilation database with clang's view of the flags (nothing is built).
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_EXPORT_COMPILE_COMMANDS=ON -DSUPERTWIST_BUILD_BENCHMARKS=OFF -DSUPERTWIST_BUILD_PYTHON=OFF \
      -DSUPERTWIST_WITH_MPI=OFF > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log" >&2; exit 2; }

mapfile -t sources < <(find lib/supertwist -name '*.cpp' -not -path '*/test/*' | sort)
status=0

echo "lint: clang-tidy on ${#sources[@]} files"
if ! run-clang-tidy-14 -quiet -p "$build" -j "$jobs" -clang-tidy-binary clang-tidy-14 \
     "${sources[@]/#/$PWD/}" > "$build/clang-tidy.log" 2>&1; then
  sed 's/\x1b\[[0-9;]*m//g' "$build/clang-tidy.log" | grep -E 'warning:|error:' | sort -u >&2
  echo "lint: clang-tidy found problems (full log: $build/clang-tidy.log)" >&2
  status=1
fi

echo "lint: cppcheck on lib/"
if ! cppcheck --enable=warning,performance,portability --std=c++20 --language=c++ --inline-suppr \
     --error-exitcode=1 --quiet -j "$jobs" -I lib --suppress=missingIncludeSystem \
     --template='{file}:{line}: {severity}: {message} [{id}]' "${sources[@]}" 2> "$build/cppcheck.log"; then
  cat "$build/cppcheck.log" >&2
  echo "lint: cppcheck found problems" >&2
  status=1
elif [ -s "$build/cppcheck.log" ]; then
  cat "$build/cppcheck.log" >&2
  status=1
fi
[ $status -eq 0 ] && echo "lint: clean (clang-tidy, cppcheck)"
exit $status
