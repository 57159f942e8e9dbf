#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (ASan + UBSan + coverage) into build-fuzz/ and
# runs each for a bounded time on a copy of its seed corpus (fuzz/corpus/<target>/). Fails on the
# first crash, leak, sanitizer report or non-InputError exception; the input that caused it is
# left in build-fuzz/artifacts/. Prints the executions per target (recorded in docs/reliability.md).
# Usage: scripts/fuzz.sh [seconds per target, default 60] [target ...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true

packages=(clang-14 libclang-rt-14-dev libomp-14-dev cmake ninja-build)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "fuzz: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

jobs="${FUZZ_BUILD_JOBS:-2}"
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
      -DPEBBLEDEM_FUZZ=ON -DPEBBLEDEM_BUILD_TESTS=OFF -DPEBBLEDEM_BUILD_BENCH=OFF -DCMAKE_UNITY_BUILD=ON >/dev/null
targets=("$@")
if ((${#targets[@]} == 0)); then
  for f in fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi
cmake --build build-fuzz -j "$jobs" --target "${targets[@]}"

mkdir -p build-fuzz/artifacts
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export OMP_NUM_THREADS=1
status=0
printf '%-20s %12s %10s %8s\n' target executions exec/s corpus
for t in "${targets[@]}"; do
  name="${t#fuzz_}"
  work="build-fuzz/corpus/$name"
  mkdir -p "$work"
  cp -n fuzz/corpus/"$name"/* "$work"/ 2>/dev/null || true
  log="build-fuzz/$t.log"
  # -rss_limit_mb: a reader that allocates without bound is a finding too.
  if ! build-fuzz/fuzz/"$t" "$work" -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=10 \
       -max_len=65536 -artifact_prefix=build-fuzz/artifacts/"$name"- -print_final_stats=1 >"$log" 2>&1; then
    echo "fuzz: $t FAILED; see $log and build-fuzz/artifacts/" >&2
    grep -E "ERROR|SUMMARY|threw|Test unit written" "$log" | head -20 >&2 || true
    status=1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  size=$(ls "$work" | wc -l)
  printf '%-20s %12s %10s %8s\n' "$name" "$runs" "$rate" "$size"
done
exit "$status"
