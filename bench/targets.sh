#!/usr/bin/env bash
# Every target of issue 5 measured in one sitting on one build, by the scripts that measure each
# one (docs/performance.md, "Where issue 5 stands"), with a table of what was measured against
# each target and whether it was met:
#   1. 3x LIGGGHTS's particle-steps/s on 1 thread, the paper's bed (8,000 pebbles) and at 512,000
#      (bench/vs_liggghts.sh), the platen stress of both codes at the same strain;
#   2. 20 M particle-steps/s a core (the same runs);
#   3. a speed-up of 1.8 on 2 cores (bench/two_cores.sh: 2 thread ranks against 1 thread, and the
#      ceiling of two independent jobs);
#   4. the cost a particle-step flat with size: the 8,000 bed against the same bed tiled along its
#      periodic axis to 64,000 and 512,000 pebbles, in alternating rounds (bench/compare_builds.sh);
#   5. peak memory at most 1 KB a pebble: the engine at 512,000 pebbles (`pebbledem bench`), and
#      whole `pebbledem run`s of the tiled bed to 6 MPa and back at 8,000 and 40,000 pebbles;
#   6. the paper's study (7 beds of 8,000 pebbles, to 6 MPa and back) in 10 minutes on 2 cores,
#      quasi-static: bed A.1 at half the platen speed within 2 % (bench/quasi_static_check.sh).
#
#   bench/targets.sh [--build DIR] [--out DIR] [--quick]
#
# Writes OUT (default results/targets): targets.md and targets.csv (target, threshold, measured,
# met, command), scaling.png (ns a particle-step against pebbles, both codes), stress_vs_liggghts.png
# (platen stress against strain, both codes, the 8,000 bed), and each script's own outputs in a
# folder of its own. About 18 minutes on the 2-core VM; --quick (about 2 minutes) leaves out the
# 512,000-pebble LIGGGHTS run, the 512,000 strip, the 40,000-pebble run, the study and the
# quasi-static check, and says so in the table. Nothing else should run meanwhile: the two-core
# figures need both cores. Needs the bench cache (made by the first `pebbledem bench`).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/needs.sh
source "$here/bench/needs.sh"
bench_needs python3 python3
build=$here/build-perf
out=$here/results/targets
quick=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --quick) quick=1; shift ;;
    -h|--help) sed -n '2,/^set /{/^set /d;p}' "$0"; exit 0 ;;
    *) echo "targets.sh: unknown option $1 (expected --build DIR, --out DIR, --quick)" >&2; exit 2 ;;
  esac
done
build=$(cd "$build" && pwd)
[[ -x $build/pebbledem ]] || { echo "targets.sh: no $build/pebbledem (build it first: scripts/setup.sh, or a Release build-perf)" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)
log=$out/log.txt
: > "$log"
say() { echo "[$(date -u +%H:%M:%S)] $*" | tee -a "$log" >&2; }
cd "$here"
# The bench cache: the packed bed A.1 and its 3 MPa state, made once.
"$build/pebbledem" bench examples/paper/A1.toml --steps 1 --warmup 0 --repeats 1 --threads 1 -q > /dev/null
{
  echo "commit $(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)$(git -C "$here" diff --quiet 2>/dev/null || echo ' (with local changes)')"
  echo "build $build"
  echo "machine $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, $(awk '/MemTotal/ { printf "%.1f GiB", $2 / 2^20 }' /proc/meminfo)"
  echo "start $(date -u '+%Y-%m-%d %H:%M UTC'), load $(cut -d' ' -f1-3 /proc/loadavg)"
} > "$out/sitting.txt"
cat "$out/sitting.txt" >&2

say "1-2/6 against LIGGGHTS, 8,000 pebbles"
"$here/bench/vs_liggghts.sh" --build "$build" --steps 3000 --repeats 3 --out "$out/vs_liggghts_8000" > "$out/vs_liggghts_8000.txt"
if (( ! quick )); then
  say "1-2/6 against LIGGGHTS, 512,000 pebbles"
  "$here/bench/vs_liggghts.sh" --build "$build" --tile 1,64 --steps 300 --repeats 3 --trace-every 30 \
    --out "$out/vs_liggghts_512000" > "$out/vs_liggghts_512000.txt"
fi

say "3/6 two cores"
JSON=$out/two_cores.json "$here/bench/two_cores.sh" "$build" 5 1,1 3000 > "$out/two_cores.txt"

say "4/6 flat cost: 8,000 against 64,000 pebbles"
flat() {  # TILE STEPS ROUNDS NAME
  WARMUP=20 A_EXTRA="--steps 2000" B_EXTRA="--tile $1 --steps $2" JSON=$out/$4.json \
    "$here/bench/compare_builds.sh" "$build" "$build" "$3" -- examples/paper/A1.toml --threads 1 > "$out/$4.txt"
}
flat 1,8 256 $(( quick ? 4 : 10 )) flat_64000
if (( ! quick )); then
  say "4/6 flat cost: 8,000 against 512,000 pebbles"
  flat 1,64 128 10 flat_512000
fi

say "5/6 memory of whole runs to 6 MPa and back"
# shellcheck source=bench/tile_bed.sh
source "$here/bench/tile_bed.sh"
whole_run() {  # TILES
  local dir=$out/run_$1
  rm -rf "$dir"
  mkdir -p "$dir"
  tile_bed "$build" "$1" 6 "$dir" > /dev/null
  "$build/pebbledem" run "$dir/bed.toml" --packing "$dir/packing.csv" --threads 1 --quiet \
    --out "$dir/out" > "$dir/run.log"
  rm -f "$dir/packing.csv" "$dir"/out/particles_*.vtu  # (large, and not needed for the figures)
}
whole_run 1
(( quick )) || whole_run 5

if (( ! quick )); then
  say "6/6 the paper's study"
  rm -rf "$out/study"
  start=$EPOCHREALTIME
  "$build/pebbledem" study examples/paper/study.toml --out "$out/study" --quiet > "$out/study.log"
  awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { print b - a }' > "$out/study_wall_s.txt"
  say "6/6 quasi-static: bed A.1 at half the platen speed"
  rm -rf "$out/quasi_static"
  PEBBLEDEM=$build/pebbledem PACKING=$out/study/A.1/packing.csv "$here/bench/quasi_static_check.sh" examples/paper/A1.toml 8000 \
    "$out/quasi_static" > "$out/quasi_static.txt"
fi
echo "end $(date -u '+%Y-%m-%d %H:%M UTC'), load $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/sitting.txt"

say "summary"
python3 "$here/bench/targets_summary.py" "$out"
cat "$out/targets.md"
