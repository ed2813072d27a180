#!/usr/bin/env bash
# Installs the Debian packages supertwist needs, only when some are missing.
# Idempotent: a machine that has everything runs no apt command at all.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev nettle-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-dev pybind11-dev python3-numpy python3-matplotlib python3-pytest
)
# Extra groups, asked for by targets that need them: `install-deps.sh mpi`, `... node`, `... fuzz`,
# `... lint` (clang-tidy, cppcheck and clang-format for `make lint` and `make format-check`).
for extra in "$@"; do
  case "$extra" in
    mpi) packages+=(libopenmpi-dev openmpi-bin) ;;
    node)
      # Node.js may come from elsewhere than Debian (e.g. an image's own build, with its npm);
      # Debian's npm package would conflict with it, so ask for the commands, not the packages.
      if ! command -v node > /dev/null || ! command -v npm > /dev/null; then packages+=(nodejs npm); fi ;;
    fuzz) packages+=(clang libclang-rt-14-dev) ;;
    lint) packages+=(clang clang-tidy clang-format cppcheck) ;;
    *) echo "install-deps.sh: unknown group '$extra' (known: mpi, node, fuzz, lint)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
