#!/usr/bin/env bash
# Installs pebbledem's Debian packages (as root on a fresh machine) and builds it into build/.
# Usage: scripts/setup.sh [extra cmake options]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ninja-build pkg-config git
          libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
          libgtest-dev googletest libbenchmark-dev libomp-dev gnuplot-nox
          libopenmpi-dev openmpi-bin)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# MPI domain decomposition on (mpirun -np N build/pebbledem run ...; docs/scaling.md); the same
# binary runs serially without mpirun. -DPEBBLEDEM_MPI=OFF after the script's arguments builds without.
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPEBBLEDEM_MPI=ON "$@" >/dev/null
cmake --build build -j "$(nproc)"
