#!/usr/bin/env bash
# Sourced by bench/tiled_run.sh and bench/run_memory.sh: bed A.1 tiled along its periodic axis y,
# as a packing and a config for `pebbledem run`.
#   tile_bed BUILD TILES STRESS_MPA OUT_DIR
# writes OUT_DIR/packing.csv (TILES copies of the packing `pebbledem bench` caches for bed A.1,
# packed by the first call if it is not there yet, side by side along y) and OUT_DIR/bed.toml
# (examples/paper/A1.toml with that bed's pebble count and width, the stress, 2 snapshots and no
# checkpoints); sets TILED_PEBBLES.
tile_bed() {
  local build=$1 tiles=$2 stress=$3 out=$4 here
  here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  bench_once() { (cd "$here" && "$build/pebbledem" bench examples/paper/A1.toml --steps 1 --warmup 0 --repeats 1 --threads 1 --time-blocks 1 2>&1 >/dev/null); }
  bench_once > /dev/null
  local packing
  packing=$(bench_once | sed -n 's/^bench: cached packing //p' | head -1)
  [[ $packing == /* ]] || packing=$here/$packing
  [[ -f $packing ]] || { echo "tile_bed: no cached packing of examples/paper/A1.toml (got '$packing')" >&2; return 1; }
  local half_y_mm
  half_y_mm=$(python3 - "$packing" "$tiles" "$out/packing.csv" <<'PY'
import csv, sys
src, tiles, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
rows = list(csv.DictReader(open(src)))
half_y = 15 * 0.25e-3  # bed A.1: periodic y = +-15 R
with open(out, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    n = 0
    for t in range(tiles):
        shift = (2 * t - (tiles - 1)) * half_y
        for r in rows:
            r = dict(r)
            r["id"] = str(n)
            r["y_m"] = repr(float(r["y_m"]) + shift)
            w.writerow(r)
            n += 1
print(f"{1e3 * tiles * half_y!r}")
PY
)
  TILED_PEBBLES=$(( $(wc -l < "$out/packing.csv") - 1 ))
  TILED_FROM=$packing
  cat "$here/examples/paper/A1.toml" > "$out/bed.toml"
  cat >> "$out/bed.toml" <<TOML
[output]
vtu_snapshots = 2
checkpoint_interval_s = 0
TOML
  # The bed's size and the stress, set in the sections A1.toml already has.
  python3 - "$out/bed.toml" "$TILED_PEBBLES" "$half_y_mm" "$stress" <<'PY'
import sys
path, pebbles, half_y, stress = sys.argv[1:]
text = open(path).read()
text = text.replace("[bed]\n", f"[bed]\nn_pebbles = {pebbles}\nhalf_width_y_mm = {half_y}\n", 1)
text = text.replace("[load]\n", f"[load]\nmax_stress_MPa = {stress}\n", 1)
open(path, "w").write(text)
PY
}
