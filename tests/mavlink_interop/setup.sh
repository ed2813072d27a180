#!/usr/bin/env bash
# ctest fixture (mavlink.interop.setup): installs the interoperability peer, the npm package
# node-mavlink (with mavlink-mappings) at the version pinned in package-lock.json, into
# DIR/node_modules (the build tree), by tests/npm_peer_setup.sh.
#   setup.sh DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
[ $# -eq 1 ] || { echo "usage: setup.sh DIR" >&2; exit 2; }
exec "$here/../npm_peer_setup.sh" "$here" "$1" node-mavlink mavlink-mappings
