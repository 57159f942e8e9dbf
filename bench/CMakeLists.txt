# Micro-benchmarks of the DEM engine's hot loops (Google Benchmark, Debian's libbenchmark-dev):
# the contact kernel per contact, the neighbour-list build per pebble, the integrator per pebble,
# the gather and a whole step. The end-to-end benchmark is `pebbledem bench` (src/cli/bench.cpp);
# bench/bed_compression.sh, bench/scaling.sh and bench/vs_liggghts.sh drive it (docs/performance.md).
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found (apt-get install libbenchmark-dev): micro-benchmarks skipped")
  return()
endif()
add_executable(bench_engine bench_engine.cpp)
target_compile_options(bench_engine PRIVATE ${PEBBLEDEM_WARNINGS})
target_link_libraries(bench_engine PRIVATE pebbledem_lib benchmark::benchmark)
target_compile_definitions(bench_engine PRIVATE PEBBLEDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The machine's divider throughput and multiply latency (the clock the cores run at), for the floor.
add_executable(bench_machine bench_machine.cpp)
target_compile_options(bench_machine PRIVATE ${PEBBLEDEM_WARNINGS})
target_link_libraries(bench_machine PRIVATE benchmark::benchmark)

# The outputs a run writes while it steps: snapshots and checkpoints, whole and the loop's part.
add_executable(bench_output bench_output.cpp)
target_compile_options(bench_output PRIVATE ${PEBBLEDEM_WARNINGS})
target_link_libraries(bench_output PRIVATE pebbledem_lib benchmark::benchmark)
