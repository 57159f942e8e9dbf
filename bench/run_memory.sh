#!/usr/bin/env bash
# A run's peak memory (docs/performance.md, "A run's memory"): bed A.1 tiled along y through
# `pebbledem run` to a low stress and back on one thread, as shipped and with one part of the
# programme changed at a time, each run's peak RSS (its summary.json's peak_rss_bytes, the process's own
# VmHWM) in MB and in bytes a pebble; then
# `pebbledem bench` on the same bed, whose figure is the engine's alone (the issue's 1 KB target).
#
#   bench/run_memory.sh [BUILD_DIR] [TILES] [MAX_STRESS_MPA]
# e.g. bench/run_memory.sh build-perf 8 0.1: 64,000 pebbles to 0.1 MPa (about 70 s a run here).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/needs.sh
source "$here/bench/needs.sh"
bench_needs python3 python3
build=${1:-$here/build-perf}
tiles=${2:-8}
stress=${3:-0.1}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$here"
# shellcheck source=bench/tile_bed.sh
source "$here/bench/tile_bed.sh"
tile_bed "$build" "$tiles" "$stress" "$tmp"
n=$TILED_PEBBLES
echo "== $n pebbles ($tiles tiles of bed A.1 along y), to $stress MPa and back, 1 thread; load: $(uptime | sed 's/.*load average: //')"
# variant name, then the python that edits the config text `t`
variants=(
  "as shipped (no checkpoints)|"
  "checkpoint every 10 s|t = t.replace('checkpoint_interval_s = 0', 'checkpoint_interval_s = 10')"
  "no time blocks|t += '\n[parallel]\ntime_blocks = 1\n'"
  "no network checks|t = t.replace('[time]\n', '[time]\nstability_check_steps = 0\n', 1)"
  "no snapshots|t = t.replace('vtu_snapshots = 2', 'vtu_snapshots = 0')"
)
printf '%-30s %10s %10s %8s\n' variant "peak MB" "B/pebble" "wall s"
for v in "${variants[@]}"; do
  name=${v%%|*} edit=${v#*|}
  python3 -c "import sys; t = open(sys.argv[1]).read()
$edit
open(sys.argv[2], 'w').write(t)" "$tmp/bed.toml" "$tmp/variant.toml"
  rm -rf "$tmp/out"
  python3 - "$name" "$n" "$build/pebbledem" run "$tmp/variant.toml" --packing "$tmp/packing.csv" --threads 1 --out "$tmp/out" -q <<'PY'
import json, subprocess, sys, time
name, pebbles, command = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
start = time.monotonic()
subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
wall = time.monotonic() - start
# The run's own peak: this Python's getrusage(RUSAGE_CHILDREN) would also count the Python itself,
# which Linux carries across the child's exec (session 30).
peak = json.load(open(command[command.index("--out") + 1] + "/summary.json"))["peak_rss_bytes"]
print(f"{name:<30} {peak / 2**20:10.1f} {peak / pebbles:10.0f} {wall:8.1f}")
PY
done
echo "pebbledem bench on the same bed (the engine alone, 300 steps):"
"$build/pebbledem" bench examples/paper/A1.toml --threads 1 --tile "1,$tiles" --steps 300 --warmup 0 --repeats 1 2>&1 | grep '^memory:'
