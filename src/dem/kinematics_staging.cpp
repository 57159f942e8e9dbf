#include "dem/kinematics_staging.h"

#include <cstdlib>
#include <vector>

#include "dem/contact_forces.h"

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif

#if defined(__GNUC__) && defined(__x86_64__) && !defined(PEBBLEDEM_NO_CLONES)
#define PEBBLEDEM_STAGE_AVX512 1
#endif

// Pebble p (owned or ghost) at kin + 12 p: [x y z r] [vx vy vz Ce] [wx wy wz Cs], each group
// 32-byte aligned, so that one 256-bit load brings a group (Ce, Cs: the pebble's elastic and shear
// compliances, from which the kernel mixes E* and G*).

namespace pebbledem::dem {

// Scalar forms (any CPU).
void fill_kinematics_scalar(const ParticleStore& s, std::size_t begin, std::size_t end, double* __restrict kin) {
  for (std::size_t p = begin; p < end; ++p) {
    double* q = kin + 12 * p;
    q[0] = s.x[p], q[1] = s.y[p], q[2] = s.z[p], q[3] = s.radius[p];
    q[4] = s.vx[p], q[5] = s.vy[p], q[6] = s.vz[p], q[7] = s.elastic_compliance[p];
    q[8] = s.wx[p], q[9] = s.wy[p], q[10] = s.wz[p], q[11] = s.shear_compliance[p];
  }
}
namespace {

// The staging's slowest loads are the seconds' copies: near in the sort but not in order, so no
// hardware prefetcher sees them coming. Out of L2 they wait on L3 or memory, and a prefetch this
// many pairs ahead hides that.
constexpr std::size_t kPrefetchStage = 64;  // pairs

void stage_scalar(const double* __restrict kin, const std::uint32_t* __restrict first, const std::uint32_t* __restrict second,
                  std::size_t from, std::size_t to, std::size_t base, double* __restrict out) {
  for (std::size_t k = from; k < to; ++k) {
    const double* a = kin + 12 * static_cast<std::size_t>(first[k]);
    const double* b = kin + 12 * static_cast<std::size_t>(second[k]);
    for (std::size_t v = 0; v < kStagedValues; ++v) {
      out[v * kStage + (k - base)] = a[v];
      out[(kStagedValues + v) * kStage + (k - base)] = b[v];
    }
  }
}

#ifdef PEBBLEDEM_STAGE_AVX512
// GCC 12's AVX-512 headers trip -Wmaybe-uninitialized on their own undefined vectors.
#pragma GCC diagnostic push
#if !defined(__clang__)  // clang has no such warning (and warns about the unknown name)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// 8 pebbles' groups of four (rows) to four vectors of 8 (columns).
// `rows` are the 8 pebbles' copies (kin + 12 p), computed once for the three groups: the stores
// below go through the intrinsics' may-alias vector types, so the compiler would otherwise reload
// every index and redo its address for each group (72 scalar instructions a side per 8 pairs).
__attribute__((target("avx512f"))) inline void transpose_rows(const double* const* rows, int group, double* o0, double* o1,
                                                               double* o2, double* o3) {
  const double* r[8];
  for (int l = 0; l < 8; ++l) r[l] = rows[l] + 4 * group;
  // a0 b0 c0 d0 a4 b4 c4 d4, and so on
  const __m512d t0 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(r[0])), _mm256_load_pd(r[4]), 1);
  const __m512d t1 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(r[1])), _mm256_load_pd(r[5]), 1);
  const __m512d t2 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(r[2])), _mm256_load_pd(r[6]), 1);
  const __m512d t3 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(r[3])), _mm256_load_pd(r[7]), 1);
  const __m512d u0 = _mm512_unpacklo_pd(t0, t1);  // a0 a1 c0 c1 a4 a5 c4 c5
  const __m512d u1 = _mm512_unpackhi_pd(t0, t1);  // b0 b1 d0 d1 b4 b5 d4 d5
  const __m512d u2 = _mm512_unpacklo_pd(t2, t3);  // a2 a3 c2 c3 a6 a7 c6 c7
  const __m512d u3 = _mm512_unpackhi_pd(t2, t3);  // b2 b3 d2 d3 b6 b7 d6 d7
  const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0), hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  _mm512_store_pd(o0, _mm512_permutex2var_pd(u0, lo, u2));
  _mm512_store_pd(o1, _mm512_permutex2var_pd(u1, lo, u3));
  _mm512_store_pd(o2, _mm512_permutex2var_pd(u0, hi, u2));
  _mm512_store_pd(o3, _mm512_permutex2var_pd(u1, hi, u3));
}

// With prefetch_limit > 0: the copies of the seconds kPrefetchStage pairs ahead (up to that pair)
// are fetched while these are staged (see kPrefetchStageAboveBytes).
__attribute__((target("avx512f"))) void stage_avx512(const double* kin, const std::uint32_t* first, const std::uint32_t* second,
                                                      std::size_t begin, std::size_t end, double* out,
                                                      std::size_t prefetch_limit) {
  std::size_t k = begin;
  for (; k + 8 <= end; k += 8) {
    const std::size_t q = k - begin;
    if (k + kPrefetchStage + 8 <= prefetch_limit)
      for (int l = 0; l < 8; ++l) {
        const double* row = kin + 12 * static_cast<std::size_t>(second[k + kPrefetchStage + static_cast<std::size_t>(l)]);
        __builtin_prefetch(row), __builtin_prefetch(row + 11);  // 96 bytes: two lines at most
      }
    for (int side = 0; side < 2; ++side) {
      const std::uint32_t* idx = (side ? second : first) + k;
      const double* rows[8];
      for (int l = 0; l < 8; ++l) rows[l] = kin + 12 * static_cast<std::size_t>(idx[l]);
      double* o = out + kStagedValues * side * kStage + q;
      for (int group = 0; group < 3; ++group) {
        double* g = o + 4 * group * kStage;
        transpose_rows(rows, group, g, g + kStage, g + 2 * kStage, g + 3 * kStage);
      }
    }
  }
  stage_scalar(kin, first, second, k, end, begin, out);
}

// Four vectors of 8 pebbles' values (columns) to their groups of four (rows).
__attribute__((target("avx512f"))) inline void transpose_columns(__m512d a, __m512d b, __m512d c, __m512d d, double* kin,
                                                                  std::size_t p, int group) {
  const __m512d u0 = _mm512_unpacklo_pd(a, b);  // a0 b0 a2 b2 a4 b4 a6 b6
  const __m512d u1 = _mm512_unpackhi_pd(a, b);  // a1 b1 a3 b3 ...
  const __m512d u2 = _mm512_unpacklo_pd(c, d);
  const __m512d u3 = _mm512_unpackhi_pd(c, d);
  const __m512i lo = _mm512_set_epi64(11, 10, 3, 2, 9, 8, 1, 0), hi = _mm512_set_epi64(15, 14, 7, 6, 13, 12, 5, 4);
  const __m512d r02 = _mm512_permutex2var_pd(u0, lo, u2);  // pebbles 0 and 2
  const __m512d r46 = _mm512_permutex2var_pd(u0, hi, u2);  // 4 and 6
  const __m512d r13 = _mm512_permutex2var_pd(u1, lo, u3);  // 1 and 3
  const __m512d r57 = _mm512_permutex2var_pd(u1, hi, u3);  // 5 and 7
  double* g = kin + 12 * p + 4 * group;
  _mm256_store_pd(g + 0 * 12, _mm512_castpd512_pd256(r02));
  _mm256_store_pd(g + 2 * 12, _mm512_extractf64x4_pd(r02, 1));
  _mm256_store_pd(g + 1 * 12, _mm512_castpd512_pd256(r13));
  _mm256_store_pd(g + 3 * 12, _mm512_extractf64x4_pd(r13, 1));
  _mm256_store_pd(g + 4 * 12, _mm512_castpd512_pd256(r46));
  _mm256_store_pd(g + 6 * 12, _mm512_extractf64x4_pd(r46, 1));
  _mm256_store_pd(g + 5 * 12, _mm512_castpd512_pd256(r57));
  _mm256_store_pd(g + 7 * 12, _mm512_extractf64x4_pd(r57, 1));
}

__attribute__((target("avx512f"))) void fill_kinematics_avx512(const ParticleStore& s, std::size_t begin, std::size_t end,
                                                                double* kin) {
  std::size_t p = begin;
  for (; p + 8 <= end; p += 8) {
    transpose_columns(_mm512_loadu_pd(&s.x[p]), _mm512_loadu_pd(&s.y[p]), _mm512_loadu_pd(&s.z[p]), _mm512_loadu_pd(&s.radius[p]),
                      kin, p, 0);
    transpose_columns(_mm512_loadu_pd(&s.vx[p]), _mm512_loadu_pd(&s.vy[p]), _mm512_loadu_pd(&s.vz[p]),
                      _mm512_loadu_pd(&s.elastic_compliance[p]), kin, p, 1);
    transpose_columns(_mm512_loadu_pd(&s.wx[p]), _mm512_loadu_pd(&s.wy[p]), _mm512_loadu_pd(&s.wz[p]),
                      _mm512_loadu_pd(&s.shear_compliance[p]), kin, p, 2);
  }
  fill_kinematics_scalar(s, p, end, kin);
}
#pragma GCC diagnostic pop
#endif

// AVX-512 where the CPU has it; PEBBLEDEM_NO_AVX512 in the environment forces the scalar staging
// (to check that both give the same bits).
bool use_avx512() {
#ifdef PEBBLEDEM_STAGE_AVX512
  static const bool yes = __builtin_cpu_supports("avx512f") && !std::getenv("PEBBLEDEM_NO_AVX512");
  return yes;
#else
  return false;
#endif
}

}  // namespace

// The interleaved copy for pebbles [begin, end) (one thread's share).
void fill_kinematics(const ParticleStore& s, std::size_t begin, std::size_t end, double* kin) {
#ifdef PEBBLEDEM_STAGE_AVX512
  if (use_avx512()) return fill_kinematics_avx512(s, begin, end, kin);
#endif
  fill_kinematics_scalar(s, begin, end, kin);
}

void stage_pairs(const double* kin, const std::uint32_t* first, const std::uint32_t* second, std::size_t begin,
                 std::size_t end, double* out, std::size_t prefetch_limit) {
#ifdef PEBBLEDEM_STAGE_AVX512
  if (use_avx512()) return stage_avx512(kin, first, second, begin, end, out, prefetch_limit);
#endif
  stage_scalar(kin, first, second, begin, end, begin, out);
}

double* KinematicsCopy::aligned(std::vector<double>& storage, std::size_t pebbles) {
  storage.resize(12 * pebbles + 8);
  const auto address = reinterpret_cast<std::uintptr_t>(storage.data());
  return storage.data() + ((64 - address % 64) % 64) / sizeof(double);
}

}  // namespace pebbledem::dem
