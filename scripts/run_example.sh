#!/usr/bin/env bash
# Installs, builds and runs the main job on the shipped example; results land in results/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build/pebbledem fit examples/crush/li4sio4_synthetic.csv --material li4sio4 --out results/fit --force
