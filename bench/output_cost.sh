#!/usr/bin/env bash
# What outputs cost the time loop (docs/performance-output.md): `pebbledem run` of the paper's bed
# A.1 tiled 64 times along its periodic y axis (512,000 pebbles, the settled packing of `pebbledem
# bench`'s cache, at rest: no loading), 300 steps, with
#   none         no snapshot, no checkpoint;
#   snap-loop    `vtu_snapshots = 30` (35 snapshots by the programme's step estimate), written in
#                the loop (PEBBLEDEM_SYNC_OUTPUT=1);
#   snap-thread  the same, written by the output thread (the default);
#   ckpt-loop    a checkpoint every 50 steps, written in the loop;
#   ckpt-thread  the same by the output thread.
# The modes alternate within each round; the medians and what each output cost the loop (its
# mode's time less none's, per output) are printed at the end. Every run is its own process; it
# starts after a `sync` and its outputs are deleted after it, so that no run pays for the files of
# the one before it (before session 19 the second snapshot mode of a round did).
#
#   bench/output_cost.sh [BUILD_DIR] [ROUNDS] [THREADS]
# CACHE= the bench cache (default results/bench-cache; made by `pebbledem bench` if empty).
# TILES= the copies along y (default 64). WORK= scratch folder (default a fresh temporary one).
# RANKS=N splits each run between N thread ranks (`--ranks N`, THREADS threads each); every rank
# then writes its own piece of each snapshot. MODES= the modes to run (default all five).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/needs.sh
source "$here/bench/needs.sh"
bench_needs python3 python3
build=${1:-$here/build-perf}
rounds=${2:-3}
threads=${3:-1}
ranks=${RANKS:-}
modes=${MODES:-none snap-loop snap-thread ckpt-loop ckpt-thread}
cache=${CACHE:-$here/results/bench-cache}
tiles=${TILES:-64}
if [[ -n "${WORK:-}" ]]; then
  work=$WORK && mkdir -p "$work"
else
  work=$(mktemp -d) && trap 'rm -rf "$work"' EXIT  # 3.3 GB of snapshots or 2 GB of checkpoints a run
fi
pebbledem="$build/pebbledem"

packing=$(ls "$cache"/pack-*/packing.csv 2>/dev/null | head -1 || true)
if [[ -z "$packing" ]]; then
  (cd "$here" && "$pebbledem" bench --cache "$cache" examples/paper/A1.toml --steps 1 --warmup 0 --repeats 1 -q > /dev/null)
  packing=$(ls "$cache"/pack-*/packing.csv | head -1)
fi

# The tiled packing: copy k shifted by (k - (tiles - 1) / 2) periods of 7.5 mm (2 x 15 R), ids renumbered.
python3 - "$packing" "$tiles" "$work/strip.csv" <<'PY'
import sys
src, tiles, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
lines = open(src).read().splitlines()
header, rows = lines[0], [l.split(',') for l in lines[1:]]
cols = header.split(',')
iy = cols.index('y_m')
with open(out, 'w') as f:
    f.write(header + '\n')
    for k in range(tiles):
        dy = (k - (tiles - 1) / 2) * 7.5e-3
        for r in rows:
            r2 = list(r)
            r2[0] = str(int(r[0]) + k * len(rows))
            r2[iy] = repr(float(r[iy]) + dy)
            f.write(','.join(r2) + '\n')
PY
pebbles=$(( $(wc -l < "$work/strip.csv") - 1 ))
for snapshots in 0 30; do
  cat > "$work/bed_$snapshots.toml" <<EOF
[bed]
n_pebbles = $pebbles
half_width_y_m = $(python3 -c "print($tiles * 3.75e-3)")

[contact]
friction = 0.2

[time]
skin_fraction = 0.05

[load]
mode = "none"
duration_s = 1.3233e-5

[output]
vtu_snapshots = $snapshots
EOF
done

echo "== $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(uptime | sed 's/.*load average: //'); $pebbles pebbles, $threads thread(s)${ranks:+ on each of $ranks thread ranks}"
log="$work/times.txt"
: > "$log"
for ((round = 1; round <= rounds; ++round)); do
  for mode in $modes; do
    config="$work/bed_0.toml" extra=(${ranks:+--ranks "$ranks"}) env=()
    case $mode in snap-*) config="$work/bed_30.toml" ;; ckpt-*) extra+=(--checkpoint-every-steps 50) ;; esac
    case $mode in *-loop) env=(PEBBLEDEM_SYNC_OUTPUT=1) ;; esac
    # The last run's files reach the disk now, not during this run (the page cache writes them back
    # in the background, with the bandwidth the loop needs).
    sync
    line=$(env "${env[@]}" "$pebbledem" run "$config" --packing "$work/strip.csv" --out "$work/out_$mode" --threads "$threads" \
           --quiet "${extra[@]}" | grep ' steps in ')
    seconds=$(echo "$line" | sed -n 's/.* steps in \([0-9.]*\) s.*/\1/p')
    echo "round $round $mode $seconds s"
    echo "$mode $seconds" >> "$log"
    # Only the index is kept (for the count below): gigabytes of snapshots left in the page cache
    # made the next run in the round slower (0.19 against 0.12 s a snapshot for the same run).
    [[ -f "$work/out_$mode/particles.pvd" ]] && cp "$work/out_$mode/particles.pvd" "$work/index_$mode.pvd"
    rm -rf "$work/out_$mode"
  done
done
python3 - "$log" "$work"/index_snap-*.pvd <<'PY'
import os, statistics, sys
times = {}
for line in open(sys.argv[1]):
    mode, s = line.split()
    times.setdefault(mode, []).append(float(s))
snapshots = open(sys.argv[2]).read().count('<DataSet') if os.path.exists(sys.argv[2]) else 0  # any snapshot mode's index
checkpoints = 300 // 50 - 1  # at steps 50 .. 250 (none after the last step)
med = {m: statistics.median(v) for m, v in times.items()}
print(f"{'mode':<12} {'median s':>9} {'per output s':>13}")
for mode, count in [('none', 0), ('snap-loop', snapshots), ('snap-thread', snapshots), ('ckpt-loop', checkpoints),
                    ('ckpt-thread', checkpoints)]:
    if mode not in med:
        continue
    per = f"{(med[mode] - med['none']) / count:.3f}" if count and 'none' in med else '-'
    print(f"{mode:<12} {med[mode]:>9.2f} {per:>13}")
print(f"{snapshots} snapshots, {checkpoints} checkpoints")
PY
echo "== load at the end: $(uptime | sed 's/.*load average: //')"
