#!/usr/bin/env bash
# Speed of `pebbledem fit` on 100 synthetic pebbles of 2,000 samples each (issue 2: "well under a
# second"). Prints the machine, the command and the median wall time of several runs, without and
# with the plots (gnuplot).
# Usage: bench/fit_speed.sh [path/to/pebbledem] [runs]
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=bench/needs.sh
source bench/needs.sh
bench_needs bc bc
binary=${1:-build/pebbledem}
runs=${2:-7}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# 1500 samples from contact to crush plus a run-in of a third of that travel: 2,000 per pebble
# (records end at the peak, as Zwick exports do).
"$binary" synth-crush --n 100 --points 1500 --run-in 0.3333 --drop-probability 0 --seed 7 --out "$work/speed.csv" >/dev/null
samples=$(($(wc -l <"$work/speed.csv") - 1))

median_of_runs() {  # command...: median wall time in seconds over $runs runs
  local times=()
  for _ in $(seq "$runs"); do
    local start end
    start=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    end=$(date +%s.%N)
    times+=("$(echo "$end - $start" | bc -l)")
  done
  printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END{m=(NR%2)?a[(NR+1)/2]:(a[NR/2]+a[NR/2+1])/2; printf "%.3f", m}'
}

command=("$binary" fit "$work/speed.csv" --material li4sio4 --out "$work/out" --force)
echo "machine: $(nproc) cores, $(lscpu | grep 'Model name' | sed 's/Model name: *//')"
echo "input: 100 pebbles, $samples samples ($((samples / 100)) per pebble)"
echo "command: pebbledem fit speed.csv --material li4sio4 --out out --force [--no-plots]"
echo "median of $runs runs, no plots:      $(median_of_runs "${command[@]}" --no-plots) s"
echo "median of $runs runs, one thread:    $(OMP_NUM_THREADS=1 median_of_runs "${command[@]}" --no-plots) s"
echo "median of $runs runs, with plots:    $(median_of_runs "${command[@]}") s"
# Stage timings of one more run, from its summary.json (read = parsing the CSV, fit = all pebbles).
"${command[@]}" --no-plots >/dev/null 2>&1
if command -v python3 >/dev/null; then
  python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['timings_s']; print('stages of one run: ' + ', '.join(f'{k} {v:.3f} s' for k, v in t.items()))" "$work/out/summary.json"
fi
