#!/usr/bin/env bash
# ctest fixtures of the interoperability tests (tests/*_interop/setup.sh): installs an npm peer at
# the version pinned in SRC/package-lock.json into DIR/node_modules (the build tree; nothing is
# installed into the source tree). Idempotent: skips npm when DIR already holds the same lock
# file and the first PACKAGE. Installs Node.js and npm through scripts/install-deps.sh if they
# are missing. Prints the installed version of each PACKAGE.
#   tests/npm_peer_setup.sh SRC DIR PACKAGE...
set -euo pipefail

if [ $# -lt 3 ]; then
  echo "usage: npm_peer_setup.sh SRC DIR PACKAGE..." >&2
  exit 2
fi
src=$1 dir=$2
shift 2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "setup.sh: node or npm missing, installing the 'node' group of scripts/install-deps.sh"
  "$here/../scripts/install-deps.sh" node
fi

mkdir -p "$dir"
cp "$src/package.json" "$src/package-lock.json" "$dir/"
stamp="$dir/node_modules/.supertwist-lock"
if [ -f "$stamp" ] && cmp -s "$stamp" "$dir/package-lock.json" &&
   [ -f "$dir/node_modules/$1/package.json" ]; then
  echo "setup.sh: $1 already installed in $dir"
  exit 0
fi
cd "$dir"
npm ci --no-audit --no-fund --loglevel=error
cp package-lock.json "$stamp"
for p in "$@"; do
  node -e "console.log('setup.sh: ' + process.argv[1], require(process.argv[1] + '/package.json').version)" "$p"
done
