#!/usr/bin/env bash
# ctest fixture (ulog.interop.setup): installs the interoperability peer, the npm package
# @foxglove/ulog at the version pinned in package-lock.json, into DIR/node_modules (the build tree;
# nothing is installed into the source tree). Idempotent: skips npm when DIR already holds the
# same lock file. Installs Node.js and npm through scripts/install-deps.sh if they are missing.
set -euo pipefail

if [ $# -ne 1 ]; then
  echo "usage: setup.sh DIR" >&2
  exit 2
fi
dir=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "setup.sh: node or npm missing, installing the 'node' group of scripts/install-deps.sh"
  "$here/../../scripts/install-deps.sh" node
fi

mkdir -p "$dir"
cp "$here/package.json" "$here/package-lock.json" "$dir/"
stamp="$dir/node_modules/.supertwist-lock"
if [ -f "$stamp" ] && cmp -s "$stamp" "$dir/package-lock.json" &&
   [ -f "$dir/node_modules/@foxglove/ulog/package.json" ]; then
  echo "setup.sh: @foxglove/ulog already installed in $dir"
  exit 0
fi
cd "$dir"
npm ci --no-audit --no-fund --loglevel=error
cp package-lock.json "$stamp"
node -e "console.log('setup.sh: @foxglove/ulog', require('@foxglove/ulog/package.json').version)"
