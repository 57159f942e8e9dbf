#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build (PEBBLEDEM_SANITIZE=ON, RelWithDebInfo with
# line tables) of the library, the CLI and the whole test suite in build-asan-rel/, run through
# CTest. Any sanitizer report aborts the test that triggered it. Tests too slow under ASan are left
# out by the regex below (they run in the plain build of scripts/run_tests.sh; docs/reliability.md):
# the end-to-end bed runs of tests/cli (pack, run and a reduced study: 100-170 s each under ASan)
# and the three 600-pebble loading cycles of tests/scenario (140-460 s each under ASan: 70 % of the
# sanitized suite's time), whose code paths (packing, compression, crushing during loading, the
# network time-step check) the reliability and validation tests cover under ASan on smaller beds;
# and the thread-rank command line's packings and its 4-rank run (ranks.MpiCli.Packing*, 80-95 s
# each, and ...SplittingBothPeriodicAxes*, 38 s), whose thread ranks the other ranks.* tests keep
# under ASan.
# Usage: scripts/sanitize.sh [ctest options]
set -euo pipefail
cd "$(dirname "$0")/.."
# Needs the packages of scripts/setup.sh (.ci/run runs scripts/run_tests.sh, which installs them, first).
jobs="${SANITIZE_BUILD_JOBS:-$(nproc)}"
cmake -S . -B build-asan-rel -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1" \
      -DPEBBLEDEM_SANITIZE=ON -DPEBBLEDEM_BUILD_BENCH=OFF -DCMAKE_UNITY_BUILD=ON >/dev/null
cmake --build build-asan-rel -j "$jobs"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
slow_under_asan='^cli\.BedCli\.|^scenario\.(LoadedNetworkStability|CrushingDuringLoading|SmallBed|LookAhead)\.|^ranks\.MpiCli\.(Packing|SplittingBothPeriodicAxes)'
ctest --test-dir build-asan-rel --output-on-failure -j "$(nproc)" -E "$slow_under_asan" --timeout 600 "$@"
