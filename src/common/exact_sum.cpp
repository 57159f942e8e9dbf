#include "common/exact_sum.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

namespace pebbledem {
namespace {
__extension__ typedef unsigned __int128 u128;  // GCC and Clang; -Wpedantic knows it as an extension
constexpr int kTopExponent = 180;  // terms of magnitude >= 2^180 go to the overflow sum
constexpr std::int64_t kDigitMask = 0xffffffffLL;
}  // namespace

void ExactSum::add(double term) {
  const auto bits = std::bit_cast<std::uint64_t>(term);
  const bool negative = (bits >> 63) != 0;
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  std::uint64_t mantissa = bits & ((std::uint64_t{1} << 52) - 1);
  if (biased == 0 && mantissa == 0) return;  // +0 and -0
  if (biased == 0x7ff) {  // inf, NaN
    overflow_ += term, ++overflow_terms_;
    return;
  }
  int exponent = -1074;  // term = mantissa * 2^exponent
  if (biased != 0) mantissa |= std::uint64_t{1} << 52, exponent = biased - 1075;
  if (exponent + 53 > kTopExponent) {
    overflow_ += term, ++overflow_terms_;
    return;
  }
  if (exponent < kLowestBit) {  // bits below the accumulator's lowest are dropped (deterministically)
    const int drop = kLowestBit - exponent;
    if (drop >= 64) return;
    mantissa >>= drop;
    exponent = kLowestBit;
    if (mantissa == 0) return;
  }
  add_scaled(mantissa, negative, exponent);
}

void ExactSum::add_scaled(std::uint64_t magnitude, bool negative, int exponent) {
  const int shift = exponent - kLowestBit;
  const int index = shift / 32;
  const u128 v = static_cast<u128>(magnitude) << (shift % 32);  // < 2^95: three digits
  const auto d0 = static_cast<std::int64_t>(static_cast<std::uint64_t>(v) & 0xffffffffu);
  const auto d1 = static_cast<std::int64_t>(static_cast<std::uint64_t>(v >> 32) & 0xffffffffu);
  const auto d2 = static_cast<std::int64_t>(static_cast<std::uint64_t>(v >> 64));
  if (negative) digit_[index] -= d0, digit_[index + 1] -= d1, digit_[index + 2] -= d2;
  else digit_[index] += d0, digit_[index + 1] += d1, digit_[index + 2] += d2;
  if (++pending_ >= (1u << 30)) normalise();
}

template <class Term>
void ExactSum::add_binned(std::size_t n, Term term_of) {
  // One integer bin per biased exponent: a bin holds up to 1,024 signed 53-bit mantissas without
  // overflow, and its sum is added to the digits as one term. Terms whose bits would not all fit
  // the digits (tiny, huge, subnormal, zero, inf, NaN) take add() in their turn, so the state is
  // the one the plain loop would leave (the digits are exact; only the overflow sum sees order,
  // and it gets its terms in the same order).
  constexpr int kBiasedLowest = kLowestBit + 1075;     // lowest biased exponent whose ulp fits
  constexpr int kBiasedHighest = kTopExponent + 1022;  // highest below the overflow sum's
  constexpr std::size_t kFlushEvery = 1024;
  // Only the bins of [lowest, highest] are ever read, and each is zeroed as the range first takes
  // it in: the terms of one call span a few exponents, and zeroing all 16 KB for every call was
  // 1.7 % of a time block's step (six walls a slab a step; docs/performance-levers.md).
  std::array<std::int64_t, 2048> bins;
  int lowest = 2048, highest = -1;
  std::size_t in_bins = 0;
  const auto take_in = [&](int biased) {
    const auto zero = [&](int from, int to) { std::fill(bins.begin() + from, bins.begin() + to + 1, 0); };
    if (highest < lowest) zero(biased, biased), lowest = highest = biased;
    else if (biased < lowest) zero(biased, lowest - 1), lowest = biased;
    else zero(highest + 1, biased), highest = biased;
  };
  const auto flush = [&] {
    for (int e = lowest; e <= highest; ++e) {
      const std::int64_t bin = bins[static_cast<std::size_t>(e)];
      if (bin == 0) continue;
      const bool negative = bin < 0;
      const std::uint64_t magnitude = negative ? 0 - static_cast<std::uint64_t>(bin) : static_cast<std::uint64_t>(bin);
      add_scaled(magnitude, negative, e - 1075);
    }
    lowest = 2048, highest = -1, in_bins = 0;
  };
  for (std::size_t k = 0; k < n; ++k) {
    const double term = term_of(k);
    const auto bits = std::bit_cast<std::uint64_t>(term);
    const int biased = static_cast<int>((bits >> 52) & 0x7ff);
    if (biased < kBiasedLowest || biased > kBiasedHighest) {
      add(term);
      continue;
    }
    const auto mantissa = static_cast<std::int64_t>((bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1} << 52));
    const std::int64_t sign = static_cast<std::int64_t>(bits) >> 63;  // 0 or -1
    if (biased < lowest || biased > highest) take_in(biased);
    bins[static_cast<std::size_t>(biased)] += (mantissa ^ sign) - sign;
    if (++in_bins == kFlushEvery) flush();
  }
  flush();
}

void ExactSum::add_products(const double* a, const double* b, std::size_t n) {
  add_binned(n, [a, b](std::size_t k) { return a[k] * b[k]; });
}

void ExactSum::add_terms(const double* terms, std::size_t n) {
  add_binned(n, [terms](std::size_t k) { return terms[k]; });
}

void ExactSum::normalise() {
  for (int k = 0; k + 1 < kDigits; ++k) {
    const std::int64_t carry = digit_[k] >> 32;  // floor division by 2^32 (arithmetic shift)
    digit_[k] &= kDigitMask;
    digit_[k + 1] += carry;
  }
  pending_ = 0;
}

void ExactSum::add(const ExactSum& other) {
  normalise();
  ExactSum o = other;
  o.normalise();
  for (int k = 0; k < kDigits; ++k) digit_[k] += o.digit_[k];
  overflow_ += o.overflow_, overflow_terms_ += o.overflow_terms_;
  pending_ = 2;
}

double ExactSum::value() const {
  ExactSum a = *this;
  a.normalise();
  const bool negative = a.digit_[kDigits - 1] < 0;
  if (negative) {
    for (auto& d : a.digit_) d = -d;
    a.normalise();
  }
  int top = kDigits - 1;
  while (top >= 0 && a.digit_[top] == 0) --top;
  double result = 0.0;
  if (top >= 0) {
    // The four digits from the top as one 128-bit integer, and whether anything lies below them.
    u128 bits = 0;
    for (int k = top; k > top - 4; --k) bits = (bits << 32) | (k >= 0 ? static_cast<std::uint64_t>(a.digit_[k]) : 0u);
    bool sticky = false;
    for (int k = top - 4; k >= 0; --k) sticky = sticky || a.digit_[k] != 0;
    const auto high = static_cast<std::uint64_t>(bits >> 64);
    const int length = 128 - std::countl_zero(high);  // the top digit is non-zero: length >= 97
    int shift = length - 53;
    std::uint64_t mantissa = static_cast<std::uint64_t>(bits >> shift);
    const u128 rest = bits & ((static_cast<u128>(1) << shift) - 1);
    const u128 half = static_cast<u128>(1) << (shift - 1);
    // Round to nearest, ties to even, with the digits below as the sticky bit.
    if (rest > half || (rest == half && (sticky || (mantissa & 1u)))) {
      if (++mantissa == (std::uint64_t{1} << 53)) mantissa >>= 1, ++shift;
    }
    result = std::ldexp(static_cast<double>(mantissa), shift + 32 * (top - 3) + kLowestBit);
    if (negative) result = -result;
  }
  return a.overflow_terms_ ? result + a.overflow_ : result;
}

void ExactSum::to_words(std::span<std::int64_t, kWords> out) {
  normalise();
  for (int k = 0; k < kDigits; ++k) out[static_cast<std::size_t>(k)] = digit_[static_cast<std::size_t>(k)];
  out[kDigits] = overflow_terms_;
}

void ExactSum::from_words(std::span<const std::int64_t, kWords> in, double overflow_sum) {
  for (int k = 0; k < kDigits; ++k) digit_[static_cast<std::size_t>(k)] = in[static_cast<std::size_t>(k)];
  overflow_terms_ = in[kDigits];
  overflow_ = overflow_sum;
  normalise();
}

}  // namespace pebbledem
