#!/usr/bin/env bash
# The end-to-end benchmark of issue 5: the paper's 8,000-pebble bed A.1 (packed once and cached
# under results/bench-cache/, then compressed once to the preload stress and cached too), then a
# fixed number of compression steps with the platen moving at the paper's speed, on 1 and 2
# threads, median of several alternating repeats. Prints particle-steps per second, the share of
# time per phase, peak memory per pebble and the final-state checksum (the same for every thread
# count), with the machine and its load.
#
#   [STEPS=3000] [REPEATS=3] bench/bed_compression.sh [BUILD_DIR] [-- extra pebbledem bench options]
#   e.g. STEPS=5000 REPEATS=5 bench/bed_compression.sh build-perf
# The bed is examples/paper/A1.toml (the study's bed A.1: the defaults with a 0.05 R skin); set
# CONFIG= to bench another (CONFIG= with nothing: the built-in defaults).
#
# OMP_WAIT_POLICY is left to the caller (libgomp's default: spin a while, then sleep), which gave
# the best two-thread speed-up on an idle machine (1.83 against 1.32 with passive,
# docs/performance.md, "End to end", "Two threads"). On a machine shared with other work, OMP_WAIT_POLICY=passive
# keeps spinning threads from taking the others' cores.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build-perf}
shift $(( $# >= 1 ? 1 : 0 ))
[[ ${1:-} == -- ]] && shift
mkdir -p "$here/results"
echo "== OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-unset}"
echo "== $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $(date -u +%FT%TZ); load: $(uptime | sed 's/.*load average: //')"
config=${CONFIG-examples/paper/A1.toml}
(cd "$here" && "$build/pebbledem" bench ${config:+"$config"} --threads 1,2 --repeats "${REPEATS:-3}" --steps "${STEPS:-3000}" --warmup 0 \
   --json results/bed_compression.json "$@")
echo "== load at the end: $(uptime | sed 's/.*load average: //')"
