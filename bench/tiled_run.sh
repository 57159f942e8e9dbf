#!/usr/bin/env bash
# A loading cycle of bed A.1 tiled along its periodic axis, through `pebbledem run` (the loading
# programme itself: rows, guards, crushing checks, checkpoints), once without time blocks and once
# with them ([parallel] time_blocks = 1, then 0: auto), on one thread: the wall time of each and
# whether every output file is the same bytes (the blocks change only the speed).
#
#   bench/tiled_run.sh [BUILD_DIR] [TILES] [MAX_STRESS_MPA]
# e.g. bench/tiled_run.sh build-perf 8 0.5: 64,000 pebbles to 0.5 MPa and back.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/needs.sh
source "$here/bench/needs.sh"
bench_needs python3 python3
build=${1:-$here/build-perf}
tiles=${2:-8}
stress=${3:-0.5}
tmp=$(mktemp -d)
trap '[[ -n ${KEEP:-} ]] || rm -rf "$tmp"' EXIT
cd "$here"
# shellcheck source=bench/tile_bed.sh
source "$here/bench/tile_bed.sh"
tile_bed "$build" "$tiles" "$stress" "$tmp"
pebbles=$TILED_PEBBLES
echo "== $pebbles pebbles ($tiles tiles of $TILED_FROM along y), to $stress MPa and back, 1 thread; load: $(uptime | sed 's/.*load average: //')"
for blocks in 1 0; do
  { cat "$tmp/bed.toml"; printf '\n[parallel]\ntime_blocks = %s\n' "$blocks"; } > "$tmp/bed$blocks.toml"
  start=$(date +%s.%N)
  "$build/pebbledem" run "$tmp/bed$blocks.toml" --packing "$tmp/packing.csv" --threads 1 --out "$tmp/out$blocks" -q
  end=$(date +%s.%N)
  python3 -c "import json,sys; s=json.load(open('$tmp/out$blocks/summary.json')); print(f'time_blocks = $blocks: {float(\"$end\") - float(\"$start\"):.1f} s wall, {s.get(\"steps\", \"?\")} steps')" 2>/dev/null ||
    echo "time_blocks = $blocks: $(python3 -c "print(f'{$end - $start:.1f}')") s wall"
done
# Snapshots list the pebbles in memory order, which the blocks' sort by slab changes: those are
# compared pebble by pebble in id order (every array's bytes); the gnuplot script names its folder.
same=0 differ=0 reordered=0
for f in $(cd "$tmp/out1" && find . -type f ! -name summary.json ! -name '*.log' ! -name '*.gp' | sort); do
  if cmp -s "$tmp/out1/$f" "$tmp/out0/$f"; then same=$((same + 1)); continue; fi
  if [[ $f == *.vtu ]] && python3 - "$tmp/out1/$f" "$tmp/out0/$f" <<'PY'
import base64, re, struct, sys
def arrays(path):
    text = open(path).read()
    out = {}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="(\w+)"(?: NumberOfComponents="(\d+)")? format="binary">\s*([A-Za-z0-9+/=]+)', text):
        kind, name, comps, data = m.group(1), m.group(2), int(m.group(3) or 1), base64.b64decode(m.group(4))
        size = {"Float64": 8, "UInt32": 4, "Int64": 8, "UInt8": 1, "Int32": 4}[kind]
        raw = data[8:8 + struct.unpack("<Q", data[:8])[0]]
        width = size * comps
        out[name] = [raw[k:k + width] for k in range(0, len(raw), width)]
    return out
a, b = arrays(sys.argv[1]), arrays(sys.argv[2])
ids_a = [struct.unpack("<I", v)[0] for v in a["id"]]
ids_b = [struct.unpack("<I", v)[0] for v in b["id"]]
order_a = sorted(range(len(ids_a)), key=ids_a.__getitem__)
order_b = sorted(range(len(ids_b)), key=ids_b.__getitem__)
per_pebble = [n for n in a if n not in ("connectivity", "offsets", "types") and len(a[n]) == len(ids_a)]
same = set(a) == set(b) and all([a[n][i] for i in order_a] == [b[n][i] for i in order_b] for n in per_pebble)
sys.exit(0 if same else 1)
PY
  then reordered=$((reordered + 1))
  else differ=$((differ + 1)); echo "differs: $f"; fi
done
echo "outputs: $same files the same bytes, $reordered snapshots the same pebble by pebble in another order, $differ differ" \
  "(summary.json and the gnuplot script left out: they hold the wall time and the folder)"
