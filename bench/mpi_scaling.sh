#!/usr/bin/env bash
# MPI strong scaling (docs/performance-mpi.md, docs/scaling.md): the paper's bed A.1
# under load (the 3 MPa state `pebbledem bench` caches) at 8,000 pebbles and tiled 4 x 8 times in
# x and y (256,000), compressed by the platen on 1 and 2 ranks of one OpenMP thread each,
# alternating, ROUNDS times; then the bed tiled 5 x 25 times (1,000,000 pebbles) on 2 ranks. Prints
# the median particle-steps per second of each case, the per-rank split of a step (arithmetic, halo
# exchange, reductions), halo bytes per step and peak memory per pebble; the load average before
# and after each case, since on a shared machine the other users' load decides what two ranks get.
#
#   bench/mpi_scaling.sh [BUILD_DIR] [ROUNDS]     (needs the bench cache: pebbledem bench once)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/needs.sh
source "$here/bench/needs.sh"
bench_needs python3 python3
build=${1:-$here/build}
rounds=${2:-5}
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive OMPI_MCA_mpi_yield_when_idle=1
cache=$(ls -d "$here"/results/bench-cache/pack-*/ 2>/dev/null | head -1)
packing=${PACKING:-${cache}preload-3000000Pa-packing.csv}
platen_z=${PLATEN_Z:-$(head -1 "${packing%.csv}.txt")}
out="$here/results/mpi_scaling"
mkdir -p "$out"
mpirun_() { mpirun -np "$1" --oversubscribe --allow-run-as-root "${@:2}"; }
echo "== $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores"
run() {  # ranks tile steps repeats tag [grid X,Y,Z]
  local json="$out/$5.json"
  echo "-- $5: load before $(cut -d' ' -f1-3 /proc/loadavg)"
  mpirun_ "$1" "$build/pebbledem" scale --packing "$packing" --platen-z-m "$platen_z" --tile "$2" --steps "$3" --repeats "$4" \
      --warmup 5 --work-cpu ${6:+--grid "$6"} --json "$json" 2>/dev/null
}
for r in $(seq 1 "$rounds"); do
  run 1 1,1 400 3 8k_1rank_$r
  run 2 1,1 400 3 8k_2ranks_$r
  run 1 4,8 40 3 256k_1rank_$r
  run 2 4,8 40 3 256k_2ranks_$r
done
run 2 5,25 20 2 1M_2ranks             # split in the periodic y (the grid chosen)
run 2 5,25 20 2 1M_2ranks_x_split 2,1,1  # split in x, the choice before session 5
echo "-- load at the end $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$out" <<'PY'
import glob, json, statistics, sys
out = sys.argv[1]
def fastest(j, kind):  # null where the run held no such meeting
    seen = [v for v in j.get(f"rank_fastest_{kind}_seconds", []) if v is not None]
    return f"{min(seen) * 1e6:.1f} us" if seen else "none"
for case in ["8k_1rank", "8k_2ranks", "256k_1rank", "256k_2ranks", "1M_2ranks", "1M_2ranks_x_split"]:
    runs = [json.load(open(f)) for f in sorted(glob.glob(f"{out}/{case}*.json")) if case.endswith("split") or "split" not in f]
    if not runs: continue
    rate = statistics.median(r["particle_steps_per_s_median"] for r in runs)
    compute = statistics.median(max(r["rank_compute_ns_per_particle_step"]) for r in runs)
    halo = statistics.median(max(r["rank_halo_seconds_per_step"]) for r in runs)
    red = statistics.median(max(r["rank_reduction_seconds_per_step"]) for r in runs)
    step = statistics.median(r["seconds_per_step_median"] for r in runs)
    work = statistics.median(r["ns_work_cpu_per_particle_step"] for r in runs)
    j = runs[0]
    print(f"{case:>12}: {j['pebbles']:>8} pebbles, {len(runs)} runs: {rate / 1e6:6.2f} M particle-steps/s (median), "
          f"step {step * 1e3:7.3f} ms = arithmetic {compute:5.1f} ns/particle-step/rank + halo {halo * 1e3:6.3f} ms + "
          f"reductions {red * 1e3:6.3f} ms (fastest refresh {fastest(j, 'refresh')}, fastest sum {fastest(j, 'sum')}, "
          f"fastest step end {fastest(j, 'step_end')}); halo {max(j['rank_halo_copies']):.0f} copies, "
          f"{max(j['rank_halo_bytes_sent_per_step']) / 1e3:.1f} kB/step/rank; CPU outside MPI {work:.1f} ns/particle-step (all ranks); "
          f"peak RSS {j['peak_rss_bytes_per_pebble']:.0f} B/pebble")
PY
