// The machine's own figures that docs/performance.md's floor needs and the VM does not show: the
// throughput of AVX-512 double square roots and divisions (do they bind the contact kernel's 5
// sqrt and 3 div a pair?) and the latency of a dependent multiply (3 cycles on Zen 4 and 5), from
// which the clock the cores actually run at follows. Each benchmark reports ns per instruction
// ("ns_per_op"); `chains` independent dependency chains hide the latency when there are enough.
#include <benchmark/benchmark.h>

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

BENCHMARK_MAIN();
