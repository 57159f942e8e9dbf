// The machine's own figures that docs/performance.md's floor needs and the VM does not show: the
// throughput of AVX-512 double square roots and divisions (do they bind the contact kernel's 5
// sqrt and 3 div a pair?) and the latency of a dependent multiply (3 cycles on Zen 4 and 5), from
// which the clock the cores actually run at follows. Each benchmark reports ns per instruction
// ("ns_per_op"); `chains` independent dependency chains hide the latency when there are enough.
// And the bandwidth from memory when a loop reads many arrays at once, as the engine's per-pebble
// sums do (about 35 arrays): the hardware prefetchers follow a limited number of streams.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <vector>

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

}  // namespace

BENCHMARK(BM_DramReadStreams)->Arg(1)->Arg(4)->Arg(8)->Arg(16)->Arg(24)->Arg(32)->Arg(48)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
