#pragma once
// An order-independent sum of doubles: every term is added exactly into a long fixed-point
// accumulator and the total is rounded once, correctly, at the end. The result is therefore the
// same bits whatever the order of the terms, however they are split between threads or MPI ranks
// (accumulators add exactly too). The wall loads that drive the loading programme and the bed's
// measurements use it, so that a run gives the same numbers on 1 rank or N (docs/scaling.md).
//
// Range: bits of weight 2^-320 .. 2^191 are kept exactly (17 digits of 32 bits, the top one signed
// and with headroom). Bits of a term below 2^-320 (about 5e-97 in SI units: no force, length or
// energy of a pebble bed) are dropped, which is still deterministic. Terms of magnitude 2^180 or
// more, infinities and NaN go to a plain `overflow` sum, so that a run that blows up still shows
// non-finite totals.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace pebbledem {

class ExactSum {
 public:
  static constexpr int kDigits = 17;
  static constexpr int kLowestBit = -320;  // weight of bit 0 of digit 0

  void add(double term);
  // Adds the n rounded products a[k] * b[k], exactly: the same state as add(a[k] * b[k]) for each
  // k, about three times faster for long runs of terms (a dot product over every pebble). Terms of
  // one exponent are summed as integers first and reach the digits once per 1,024 terms.
  void add_products(const double* a, const double* b, std::size_t n);
  // Adds the n terms, exactly: the same state as add(terms[k]) for each k, as add_products.
  void add_terms(const double* terms, std::size_t n);
  // Adds another accumulator exactly.
  void add(const ExactSum& other);
  // The correctly rounded total (plus the overflow sum when there is one).
  double value() const;
  // Digits carried so that 0 <= digit < 2^32 except the top one (signed). Needed before the
  // words are summed elsewhere (MPI) so that adding many of them cannot overflow.
  void normalise();

  // Raw form for reductions: kDigits words then the count of overflow terms; `overflow` apart.
  static constexpr int kWords = kDigits + 1;
  void to_words(std::span<std::int64_t, kWords> out);    // normalises first
  void from_words(std::span<const std::int64_t, kWords> in, double overflow_sum);
  double overflow() const { return overflow_; }

 private:
  // Adds magnitude * 2^exponent (magnitude < 2^63, exponent >= kLowestBit, below the top) exactly.
  void add_scaled(std::uint64_t magnitude, bool negative, int exponent);
  // add_products and add_terms: term(k) for k < n, binned by exponent.
  template <class Term>
  void add_binned(std::size_t n, Term term);

  std::array<std::int64_t, kDigits> digit_{};
  double overflow_ = 0.0;
  std::int64_t overflow_terms_ = 0;
  std::uint32_t pending_ = 0;  // additions since the last normalise (each adds < 2^32 per digit)
};

}  // namespace pebbledem
