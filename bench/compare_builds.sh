#!/usr/bin/env bash
# A/B timing of two builds on a shared, noisy machine: runs `pebbledem bench` from build A and
# build B alternately (A B, then B A, ...), one repeat each, and prints the median throughput of each
# (wall clock and per CPU-second) and the ratio B/A. Changes of machine load hit both alike.
#
#   bench/compare_builds.sh BUILD_A BUILD_B [ROUNDS] [-- extra pebbledem bench options]
#   e.g. bench/compare_builds.sh /tmp/base/build build-perf 5 -- --steps 2000 --threads 1
# WARMUP=N runs N untimed steps before each timed run (default 0). A_EXTRA and B_EXTRA add options
# to one side only (word-split), e.g. one build against itself with and without time blocks:
#   B_EXTRA="--time-blocks 16" bench/compare_builds.sh build-perf build-perf 4 -- --tile 1,64 --steps 128
# JSON=FILE also writes each side's rates by round, the medians, the ratio and each side's last
# `pebbledem bench` summary (pebbles, peak and engine memory) there (bench/targets.sh reads it).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=bench/needs.sh
source "$here/bench/needs.sh"
bench_needs python3 python3
a=$1 b=$2 rounds=${3:-5}
shift $(( $# >= 3 ? 3 : $# ))
[[ ${1:-} == -- ]] && shift
extra=("$@")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "A = $a, B = $b, $rounds rounds; load at start: $(uptime | sed 's/.*load average: //')"
# The order alternates by round (A B, B A, ...), so that whatever favours one place in a pair (a
# drift of the machine's speed within a round) counts for neither build. The same build on both
# sides gave B/A 1.195 over 5 rounds in fixed order, 0.994 over 7 and 0.961 over 6 alternating
# rounds (2026-12-14): single runs here spread by +-20 %, so a ratio within 5 % of 1 is noise.
for r in $(seq 1 "$rounds"); do
  order="a b"; (( r % 2 == 0 )) && order="b a"
  for side in $order; do
    dir=$a side_extra=${A_EXTRA:-}; [[ $side == b ]] && dir=$b side_extra=${B_EXTRA:-}
    # shellcheck disable=SC2086 # the side's options are meant to split into words
    (cd "$here" && "$dir/pebbledem" bench --repeats 1 --warmup "${WARMUP:-0}" -q --json "$tmp/$side.$r.json" "${extra[@]}" $side_extra > "$tmp/$side.$r.txt")
  done
done
echo "load at end: $(uptime | sed 's/.*load average: //')"
python3 - "$tmp" "$rounds" "${JSON:-}" <<'PY'
import json, statistics, sys
tmp, rounds, json_out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
def load(side):
    runs = [json.load(open(f"{tmp}/{side}.{r}.json")) for r in range(1, rounds + 1)]
    out = {}
    for k, run in enumerate(runs[0]["runs"]):
        wall = [x["runs"][k]["particle_steps_per_s_median"] for x in runs]
        cpu = [x["runs"][k]["particle_steps_per_cpu_s_median"] for x in runs]
        out[run["threads"]] = (wall, cpu, [x["runs"][k]["checksum"] for x in runs])
    return out
A, B = load("a"), load("b")
for t in A:
    wa, ca, ka = A[t]; wb, cb, kb = B[t]
    print(f"threads {t}: A {statistics.median(wa)/1e6:.3f} M pst/s ({statistics.median(ca)/1e6:.3f} per CPU-s), "
          f"B {statistics.median(wb)/1e6:.3f} M pst/s ({statistics.median(cb)/1e6:.3f} per CPU-s); "
          f"B/A wall {statistics.median(wb)/statistics.median(wa):.3f}, CPU {statistics.median(cb)/statistics.median(ca):.3f}; "
          f"checksums {'equal' if set(ka) == set(kb) and len(set(ka)) == 1 else 'DIFFER: ' + ' '.join(sorted(set(ka + kb)))}")
    print(f"threads {t}: B/A by round (wall): " + " ".join(f"{b / a:.3f}" for a, b in zip(wa, wb)))
if json_out:
    def last(side):
        j = json.load(open(f"{tmp}/{side}.{rounds}.json"))
        return {k: v for k, v in j.items() if k != "runs"}
    json.dump({"rounds": rounds,
               "threads": {str(t): {"a_wall": A[t][0], "b_wall": B[t][0], "a_median": statistics.median(A[t][0]),
                                    "b_median": statistics.median(B[t][0]),
                                    "ratio_of_medians": statistics.median(B[t][0]) / statistics.median(A[t][0]),
                                    "ratio_by_round": [b / a for a, b in zip(A[t][0], B[t][0])],
                                    "checksums_equal": set(A[t][2]) == set(B[t][2]) and len(set(A[t][2])) == 1,
                                    "a_checksums_agree": len(set(A[t][2])) == 1, "b_checksums_agree": len(set(B[t][2])) == 1} for t in A},
               "a": last("a"), "b": last("b")}, open(json_out, "w"), indent=1)
PY
