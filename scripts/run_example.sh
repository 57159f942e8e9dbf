#!/usr/bin/env bash
# Installs, builds and runs the main job: the paper's workflow on the shipped examples. Results land
# in results/: the crush-test fit (results/fit) and the quick version of the paper's seven-bed study
# (results/study: table1.md, fig4_stress_strain.png, fig5_contact_force_pdf.png, report.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build/pebbledem fit examples/crush/li4sio4_synthetic.csv --material li4sio4 --out results/fit --force
build/pebbledem study examples/paper/study.toml --quick --out results/study --force
