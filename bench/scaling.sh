#!/usr/bin/env bash
# Cost per particle-step against bed size: the paper's bed A.1 under load (the cached 3 MPa state
# of `pebbledem bench`) tiled in x and y, on one thread. Peak memory per pebble from each size's
# own process. Two kinds of tiling:
# - along the periodic y axis only (1 x 8, 1 x 64: 64,000 and 512,000 pebbles): the copies meet
#   where the periodic images met, so the bed is the same bed at rest, every copy alike, and the
#   size is the only thing that changes (no list builds in these runs, as at 8,000);
# - in x and y (2 x 4, 8 x 8): a squarer bed, but the x walls move out to the new edges and the
#   copies meet at seams where the old walls were, which settle: the bed relaxes and the lists
#   are rebuilt often (14-20 % of the time), so these rates mix size with settling.
#
#   bench/scaling.sh [BUILD_DIR] [THREADS]
# The bed is examples/paper/A1.toml (CONFIG= to change; CONFIG= with nothing: the defaults).
# SIZES="TILE STEPS;..." replaces the default list. BLOCKS=K passes --time-blocks K (default 0:
# auto, as a run: blocks of 16 steps from 40,000 pebbles on one thread; BLOCKS=1: none).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/needs.sh
source "$here/bench/needs.sh"
bench_needs python3 python3
build=${1:-$here/build-perf}
threads=${2:-1}
config=${CONFIG-examples/paper/A1.toml}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
mkdir -p "$here/results"
echo "== $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(uptime | sed 's/.*load average: //')"
printf "%6s %9s %8s %12s %14s %12s %14s %16s %9s %10s\n" tile pebbles steps "M pst/s" "ns/pst/core" "M pst/CPU-s" "peak RSS B/peb" \
  "engine B/peb" rebuilds "in blocks"
IFS=';' read -r -a sizes <<< "${SIZES:-1,1 2000;1,8 400;1,64 100;2,4 300;8,8 60}"
for spec in "${sizes[@]}"; do
  set -- $spec
  tag=$(echo "$1" | tr , x)
  # One process per size, so that the peak RSS it reports is this size's.
  (cd "$here" && "$build/pebbledem" bench ${config:+"$config"} --tile "$1" --steps "$2" --warmup 10 --repeats 3 --threads "$threads" --time-blocks "${BLOCKS:-0}" -q \
     --json "results/scaling_$tag.json" > /dev/null)
  python3 - "$here/results/scaling_$tag.json" "$1" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); r = j["runs"][0]
print(f"{sys.argv[2]:>6} {j['pebbles']:>9} {j['steps']:>8} {r['particle_steps_per_s_median'] / 1e6:>12.3f} "
      f"{1e9 * r['threads'] / r['particle_steps_per_s_median']:>14.1f} {r['particle_steps_per_cpu_s_median'] / 1e6:>12.3f} "
      f"{j['peak_rss_bytes_per_pebble']:>14.0f} {j['engine_bytes_per_pebble']:>16.0f} {r['rebuilds']:>9} "
      f"{j['timed_steps_in_time_blocks']:>10}")
PY
done
echo "== load at the end: $(uptime | sed 's/.*load average: //')"
