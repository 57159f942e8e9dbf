#!/usr/bin/env bash
# Two cores on one bed, several ways (docs/performance.md, "Two cores: thread ranks"): bed A.1 under
# load (the 3 MPa state `pebbledem bench` caches), optionally tiled, compressed by the platen with
#   serial   1 rank, 1 OpenMP thread;
#   openmp   1 rank, 2 OpenMP threads sharing the bed's arrays;
#   ranks    2 thread ranks (`--ranks 2`), each its own sub-domain, halo and arrays;
#   mpi      2 MPI ranks of 1 thread (when the build has MPI and mpirun is here);
#   pair     two independent serial runs at once, their rates added: what this machine gives two
#            jobs that share nothing, the ceiling for any split of one bed.
# Every way must end in the same state, bit for bit (the gathered state's checksum). The ways run
# in turn, the order rotated each round, ROUNDS times; printed: the median particle-steps/s of
# each and its speed-up over serial (the ratio of medians, and the median of the per-round
# ratios, since this machine's speed drifts between rounds).
#
#   bench/two_cores.sh [BUILD_DIR] [ROUNDS] [TILE] [STEPS]    (needs the bench cache: pebbledem bench once)
# JSON=FILE also writes the medians, speed-ups and round trips there (bench/targets.sh reads it).
# CONFIG=TOML is the bed the cache was made from (default examples/paper/A1.toml, as `pebbledem
# bench` uses; until session 14 the script ran the built-in defaults, whose skin is 0.2 R against
# the paper configs' 0.05 R: a longer pair list and a serial rate about 10 % lower).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/needs.sh
source "$here/bench/needs.sh"
bench_needs python3 python3
build=${1:-$here/build}
rounds=${2:-5}
tile=${3:-1,1}
steps=${4:-1500}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive} OMPI_MCA_mpi_yield_when_idle=1
cache=${CACHE:-$(ls -d "$here"/results/bench-cache/pack-*/ 2>/dev/null | head -1)}
packing=${PACKING:-${cache%/}/preload-3000000Pa-packing.csv}
[[ -f $packing ]] || { echo "two_cores.sh: no bench cache ($packing): run pebbledem bench examples/paper/A1.toml once" >&2; exit 2; }
platen_z=$(head -1 "${packing%.csv}.txt")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ways=(serial openmp ranks pair)
if "$build/pebbledem" --version >/dev/null && command -v mpirun >/dev/null && grep -q 'PEBBLEDEM_MPI:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
  ways+=(mpi)
fi
config=${CONFIG:-$here/examples/paper/A1.toml}
scale=("$build/pebbledem" scale "$config" --packing "$packing" --platen-z-m "$platen_z" --tile "$tile" --steps "$steps" --repeats 1 --warmup 10)
# Where the two CPUs sit relative to each other (this VM moves them: 72-75 ns a cache line's
# round trip when they behaved as two threads of one core, 420 ns when each had its own L3; docs/
# performance.md, "Two cores: where the VM puts them"). Printed at the start and at the end.
round_trip() {
  [[ -x $build/bench/bench_machine ]] || { echo "n/a (no $build/bench/bench_machine)"; return; }
  "$build/bench/bench_machine" --benchmark_filter=CoreToCore --benchmark_repetitions=3 2>/dev/null |
    sed -n 's/.*_median.*ns_per_round_trip=\([0-9.]*\)\(.*\)s.*/\1 \2s/p'
}
echo "== $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $(basename "$config"), tile $tile, $steps steps, $rounds rounds; OMP_WAIT_POLICY=$OMP_WAIT_POLICY; load $(cut -d' ' -f1-3 /proc/loadavg)"
trip_start=$(round_trip)
echo "== core-to-core round trip at the start: $trip_start"
for r in $(seq 1 "$rounds"); do
  n=${#ways[@]}
  for k in $(seq 0 $((n - 1))); do
    way=${ways[$(((k + r) % n))]}
    json="$tmp/$way.$r.json"
    case $way in
      serial) OMP_NUM_THREADS=1 "${scale[@]}" --threads 1 --json "$json" 2>/dev/null >/dev/null ;;
      openmp) "${scale[@]}" --threads 2 --json "$json" 2>/dev/null >/dev/null ;;
      ranks) OMP_NUM_THREADS=1 "${scale[@]}" --ranks 2 --json "$json" 2>/dev/null >/dev/null ;;
      pair)
        OMP_NUM_THREADS=1 "${scale[@]}" --threads 1 --json "$json.a" 2>/dev/null >/dev/null &
        OMP_NUM_THREADS=1 "${scale[@]}" --threads 1 --json "$json.b" 2>/dev/null >/dev/null
        wait
        python3 -c "import json,sys; a,b=(json.load(open(f)) for f in sys.argv[2:]); a['particle_steps_per_s_median']+=b['particle_steps_per_s_median']; json.dump(a,open(sys.argv[1],'w'))" \
          "$json" "$json.a" "$json.b" ;;
      mpi) OMP_NUM_THREADS=1 mpirun -np 2 --oversubscribe --allow-run-as-root "${scale[@]}" --json "$json" 2>/dev/null >/dev/null ;;
    esac
  done
done
trip_end=$(round_trip)
echo "load at the end $(cut -d' ' -f1-3 /proc/loadavg); core-to-core round trip at the end: $trip_end"
python3 - "$tmp" "$rounds" "${JSON:-}" "$trip_start" "$trip_end" "${ways[@]}" <<'PY'
import json, statistics, sys
tmp, rounds, json_out, trip_start, trip_end, ways = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6:]
rate = {w: [json.load(open(f"{tmp}/{w}.{r}.json"))["particle_steps_per_s_median"] for r in range(1, rounds + 1)] for w in ways}
pebbles = json.load(open(f"{tmp}/serial.1.json"))["pebbles"]
sums = {json.load(open(f"{tmp}/{w}.{r}.json")).get("checksum") for w in ways for r in range(1, rounds + 1)}
print(f"{pebbles} pebbles; final state bitwise identical for every way and round: {'yes' if len(sums) == 1 else 'NO: ' + ' '.join(sorted(map(str, sums)))}")
print(f"{'way':8} {'M particle-steps/s (median; min-max)':38} {'speed-up (of medians)':22} {'speed-up (median of rounds)':28} rounds")
for w in ways:
    m = statistics.median(rate[w])
    per_round = [a / s for a, s in zip(rate[w], rate["serial"])]
    print(f"{w:8} {m / 1e6:6.2f} ({min(rate[w]) / 1e6:.2f}-{max(rate[w]) / 1e6:.2f}){'':19} {m / statistics.median(rate['serial']):6.3f}{'':16} "
          f"{statistics.median(per_round):6.3f}{'':22} " + " ".join(f"{x:.2f}" for x in per_round))
if json_out:
    serial = statistics.median(rate["serial"])
    json.dump({"pebbles": pebbles, "rounds": rounds, "bitwise_identical": len(sums) == 1,
               "round_trip_start": trip_start, "round_trip_end": trip_end,
               "ways": {w: {"median_particle_steps_per_s": statistics.median(rate[w]), "per_round_particle_steps_per_s": rate[w],
                            "speedup_of_medians": statistics.median(rate[w]) / serial,
                            "speedup_median_of_rounds": statistics.median(a / s for a, s in zip(rate[w], rate["serial"]))}
                        for w in ways}}, open(json_out, "w"), indent=1)
PY
