#!/usr/bin/env bash
# `make format` / `make format-check`: clang-format (style in .clang-format) over every C++ file of
# the project -- the tracked ones in a git checkout, else every .cpp/.hpp outside build folders.
#   scripts/format.sh          rewrite the files in place
#   scripts/format.sh --check  change nothing; list each file that differs and fail if any does
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format > /dev/null ||
  { echo "format: clang-format missing (scripts/install-deps.sh lint)" >&2; exit 2; }
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
else
  mapfile -t files < <(find lib apps bench fuzz python tests -name '*.[ch]pp' -not -path '*/build*' | sort)
fi
if [ "${1:-}" = "--check" ]; then
  log=$(mktemp)
  trap 'rm -f "$log"' EXIT
  if ! clang-format --dry-run -Werror "${files[@]}" 2> "$log"; then
    grep -oE '^[^:]+:[0-9]+:[0-9]+: error' "$log" | cut -d: -f1 | sort -u |
      sed 's/^/format: differs from .clang-format: /' >&2
    echo "format: run 'make format' to fix" >&2
    exit 1
  fi
  echo "format: ${#files[@]} files match .clang-format"
else
  clang-format -i "${files[@]}"
  echo "format: ${#files[@]} files formatted"
fi
