// The machine's own figures that docs/performance.md's floor needs and the VM does not show: the
// throughput of AVX-512 double square roots and divisions (do they bind the contact kernel's 5
// sqrt and 3 div a pair?) and the latency of a dependent multiply (3 cycles on Zen 4 and 5), from
// which the clock the cores actually run at follows. Each benchmark reports ns per instruction
// ("ns_per_op"); `chains` independent dependency chains hide the latency when there are enough.
// And the bandwidth from memory when a loop reads many arrays at once, as the engine's per-pebble
// sums do (about 35 arrays): the hardware prefetchers follow a limited number of streams. And
// the time a cache line takes from one core to another and back (how far apart two threads are).
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>
#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>

namespace {

// GCC 12's AVX-512 headers trip -Wuninitialized on their own undefined vectors.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

enum class Op { sqrt, div, mul };

template <Op op, int chains>
__attribute__((target("avx512f"), noipa)) double run_chains(long iterations, double start) {
  __m512d a[chains];
  for (int i = 0; i < chains; ++i) a[i] = _mm512_set1_pd(start + 1e-3 * i);
  const __m512d one = _mm512_set1_pd(1.0), factor = _mm512_set1_pd(0.99999999);
  for (long n = 0; n < iterations; ++n)
    for (int i = 0; i < chains; ++i) {
      if constexpr (op == Op::sqrt) a[i] = _mm512_sqrt_pd(a[i]);  // converges to 1: no subnormals
      if constexpr (op == Op::div) a[i] = _mm512_div_pd(one, a[i]);
      if constexpr (op == Op::mul) a[i] = _mm512_mul_pd(a[i], factor);
    }
  double sum = 0;
  for (int i = 0; i < chains; ++i) sum += _mm512_reduce_add_pd(a[i]);
  return sum;
}
#pragma GCC diagnostic pop

template <Op op, int chains>
void BM_Zmm(benchmark::State& state) {
  if (!__builtin_cpu_supports("avx512f")) {
    state.SkipWithError("no AVX-512");
    return;
  }
  constexpr long kIterations = 100000;
  double start = 1.5;
  benchmark::DoNotOptimize(start);  // not a constant the compiler could fold the chains from
  for (auto _ : state) benchmark::DoNotOptimize(run_chains<op, chains>(kIterations, start));
  state.counters["ns_per_op"] = benchmark::Counter(static_cast<double>(state.iterations()) * kIterations * chains,
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_Zmm<Op::sqrt, 1>)->Name("BM_VsqrtpdZmmLatency");
BENCHMARK(BM_Zmm<Op::sqrt, 16>)->Name("BM_VsqrtpdZmmThroughput");
BENCHMARK(BM_Zmm<Op::div, 1>)->Name("BM_VdivpdZmmLatency");
BENCHMARK(BM_Zmm<Op::div, 16>)->Name("BM_VdivpdZmmThroughput");
BENCHMARK(BM_Zmm<Op::mul, 1>)->Name("BM_VmulpdZmmLatency");
#endif

namespace {

// Reads a 512 MB buffer (far beyond any cache) as `streams` arrays side by side, a cache line of
// each in turn, the way a structure-of-arrays loop reads its fields. Reports GB/s. The arrays'
// starts are staggered by a page and a line each, so that they do not alias in the caches' sets
// (which would measure conflicts, not streams).
void BM_DramReadStreams(benchmark::State& state) {
  const auto streams = static_cast<std::size_t>(state.range(0));
  constexpr std::size_t kDoubles = std::size_t{64} << 20;
  static std::vector<double> buffer(kDoubles, 1.0);
  constexpr std::size_t kStagger = (4096 + 64) / sizeof(double);
  const std::size_t length = (kDoubles - streams * kStagger) / streams / 8 * 8;
  std::vector<const double*> arrays(streams);
  for (std::size_t k = 0; k < streams; ++k) arrays[k] = buffer.data() + k * (length + kStagger);
  for (auto _ : state) {
    double sum = 0;
    for (std::size_t i = 0; i < length; i += 8)
      for (std::size_t k = 0; k < streams; ++k) {
        const double* line = arrays[k] + i;
        sum += ((line[0] + line[1]) + (line[2] + line[3])) + ((line[4] + line[5]) + (line[6] + line[7]));
      }
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * length * streams * sizeof(double)));
}

// One cache line passed back and forth between two threads, each waiting for the other's write:
// the time of a round trip, which is what a thread pays to read a line the other thread has just
// written (the partners across a share's boundary in the contact kernel and the sums). On one
// L3 that is some 50-100 ns; between cores on different L3s (or sockets) several times that.
// The two threads are pinned to the first two CPUs the process may use, where there are two.
void BM_CoreToCoreRoundTrip(benchmark::State& state) {
  // The first two CPUs this process may use.
  static const std::vector<int> cpus = [] {
    std::vector<int> found;
#if defined(__linux__)
    cpu_set_t allowed;
    if (sched_getaffinity(0, sizeof allowed, &allowed) == 0)
      for (int c = 0; c < CPU_SETSIZE && found.size() < 2; ++c)
        if (CPU_ISSET(c, &allowed)) found.push_back(c);
#endif
    return found;
  }();
  if (cpus.size() < 2) {
    // Two spinning threads on one CPU would take a time slice a trip.
    state.SkipWithError("needs two CPUs");
    return;
  }
#if defined(__linux__)
  cpu_set_t before;
  const bool had_affinity = pthread_getaffinity_np(pthread_self(), sizeof before, &before) == 0;
#endif
  const auto pin = [&](std::size_t k) {
#if defined(__linux__)
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpus[k], &one);
    pthread_setaffinity_np(pthread_self(), sizeof one, &one);
#else
    (void)k;
#endif
  };
  constexpr std::int64_t kTrips = 100000;
  alignas(64) std::atomic<std::int64_t> turn{0};
  std::atomic<bool> stop{false};
  // The partner answers every odd value with the next even one until told to stop.
  std::thread partner([&] {
    pin(1);
    std::int64_t seen = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      const std::int64_t v = turn.load(std::memory_order_acquire);
      if (v != seen && (v & 1)) turn.store(v + 1, std::memory_order_release), seen = v + 1;
    }
  });
  pin(0);
  std::int64_t value = 0;
  for (auto _ : state) {
    for (std::int64_t k = 0; k < kTrips; ++k) {
      turn.store(++value, std::memory_order_release);
      ++value;
      while (turn.load(std::memory_order_acquire) != value) {
      }
    }
  }
  stop.store(true), partner.join();
#if defined(__linux__)
  if (had_affinity) pthread_setaffinity_np(pthread_self(), sizeof before, &before);  // the next benchmarks run unpinned
#endif
  const auto trips = static_cast<double>(state.iterations() * kTrips);
  state.counters["ns_per_round_trip"] = benchmark::Counter(trips, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_CoreToCoreRoundTrip)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DramReadStreams)->Arg(1)->Arg(4)->Arg(8)->Arg(16)->Arg(24)->Arg(32)->Arg(48)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
