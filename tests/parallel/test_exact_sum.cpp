// common/exact_sum.h: the sum is exact and correctly rounded, so the same bits in any order.
// A plain running sum fails these: 1e16 + 1 - 1e16 in that order gives 0, and the shuffled sums
// of a wide-range set differ in their last bits.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "common/exact_sum.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace parallel_exact_sum_test {

using pebbledem::ExactSum;

namespace {
double sum_of(const std::vector<double>& terms) {
  ExactSum s;
  for (double t : terms) s.add(t);
  return s.value();
}
}  // namespace

TEST(ExactSum, CancellationAndRoundingAreExact) {
  EXPECT_EQ(sum_of({1e16, 1.0, -1e16}), 1.0);
  EXPECT_EQ(sum_of({0.1, 0.2}), 0.1 + 0.2);  // one rounding: the same as the hardware's
  EXPECT_EQ(sum_of({1.0, std::ldexp(1.0, -53)}), 1.0);  // tie to even
  EXPECT_EQ(sum_of({1.0, std::ldexp(1.0, -53), std::ldexp(1.0, -100)}), std::nextafter(1.0, 2.0));  // sticky bit
  EXPECT_EQ(sum_of({-3.5, 1.25}), -2.25);
  EXPECT_EQ(sum_of({}), 0.0);
  EXPECT_EQ(sum_of({5e-300, -5e-300}), 0.0);
  EXPECT_TRUE(std::isnan(sum_of({1.0, std::numeric_limits<double>::quiet_NaN()})));
  EXPECT_EQ(sum_of({1.0, std::numeric_limits<double>::infinity()}), std::numeric_limits<double>::infinity());
}

// add_products sums by exponent bins first; it must leave the very state of the plain loop of
// add(a[k] * b[k]), for terms across the whole range: digits (to_words), overflow sum and value.
TEST(ExactSum, ProductsLeaveTheStateOfThePlainLoop) {
  std::mt19937_64 rng(11);
  const double special[] = {0.0, -0.0, std::ldexp(1.0, -1074), -std::ldexp(3.0, -1060), std::ldexp(1.0, -330),
                            std::ldexp(1.5, -320), std::ldexp(1.0, 127), -std::ldexp(1.0, 126), std::ldexp(1.0, 170),
                            std::numeric_limits<double>::infinity(), 1e300, -1e300};
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<double> a, b;
    const int span = trial < 3 ? 8 : 400;  // narrow: many terms in one bin (flushes at 1,024); wide: every path
    for (int k = 0; k < 5000; ++k) {
      a.push_back(std::ldexp(std::uniform_real_distribution<double>(-1, 1)(rng), std::uniform_int_distribution<int>(-span, span / 2)(rng)));
      b.push_back(std::ldexp(std::uniform_real_distribution<double>(-1, 1)(rng), std::uniform_int_distribution<int>(-span, span / 2)(rng)));
      if (trial % 3 == 2 && k % 97 == 0) a.back() = special[static_cast<std::size_t>(k / 97) % std::size(special)], b.back() = 1.0;
    }
    ExactSum plain, batched;
    for (std::size_t k = 0; k < a.size(); ++k) plain.add(a[k] * b[k]);
    batched.add_products(a.data(), b.data(), a.size());
    std::array<std::int64_t, ExactSum::kWords> wp{}, wb{};
    plain.to_words(wp), batched.to_words(wb);
    EXPECT_EQ(wp, wb) << "trial " << trial;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(plain.overflow()), std::bit_cast<std::uint64_t>(batched.overflow()));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(plain.value()), std::bit_cast<std::uint64_t>(batched.value()));
  }
  // All terms equal and large (2^52 <= mantissa < 2^53 each): 5,000 in one bin would overflow it
  // without the flushes.
  std::vector<double> big(5000, -(std::ldexp(1.0, 60) - 1024.0)), one(5000, 1.0);
  ExactSum plain, batched;
  for (double t : big) plain.add(t);
  batched.add_products(big.data(), one.data(), big.size());
  EXPECT_EQ(plain.value(), batched.value());
  EXPECT_EQ(batched.value(), -5000.0 * (std::ldexp(1.0, 60) - 1024.0));
}

// add_terms (the wall loads' sums, every step): the state of add() a term, specials included.
TEST(ExactSum, TermsLeaveTheStateOfThePlainLoop) {
  std::mt19937_64 rng(12);
  std::vector<double> terms;
  for (int k = 0; k < 5000; ++k)
    terms.push_back(std::ldexp(std::uniform_real_distribution<double>(-1, 1)(rng), std::uniform_int_distribution<int>(-400, 200)(rng)));
  terms[17] = std::ldexp(1.0, -1074), terms[400] = -0.0, terms[1000] = 1e300, terms[3000] = std::numeric_limits<double>::infinity();
  ExactSum plain, batched;
  for (double t : terms) plain.add(t);
  batched.add_terms(terms.data(), terms.size());
  std::array<std::int64_t, ExactSum::kWords> wp{}, wb{};
  plain.to_words(wp), batched.to_words(wb);
  EXPECT_EQ(wp, wb);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(plain.overflow()), std::bit_cast<std::uint64_t>(batched.overflow()));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(plain.value()), std::bit_cast<std::uint64_t>(batched.value()));
}

TEST(ExactSum, AnyOrderAndAnySplitGiveTheSameBits) {
  std::mt19937_64 rng(7);
  std::vector<double> terms;
  for (int k = 0; k < 5000; ++k)
    terms.push_back(std::ldexp(std::uniform_real_distribution<double>(-1, 1)(rng), std::uniform_int_distribution<int>(-60, 40)(rng)));
  const double reference = sum_of(terms);
  // The exact value in long double pieces would need more bits; check against a sorted
  // two-sum-free reference instead: shuffles, and halves summed apart then added.
  bool plain_differs = false;
  double plain_reference = 0;
  for (double t : terms) plain_reference += t;
  for (int trial = 0; trial < 20; ++trial) {
    std::shuffle(terms.begin(), terms.end(), rng);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(sum_of(terms)), std::bit_cast<std::uint64_t>(reference));
    ExactSum a, b;
    for (std::size_t k = 0; k < terms.size(); ++k) (k % 3 ? a : b).add(terms[k]);
    a.add(b);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.value()), std::bit_cast<std::uint64_t>(reference));
    double plain = 0;
    for (double t : terms) plain += t;
    plain_differs = plain_differs || plain != plain_reference;
  }
  EXPECT_TRUE(plain_differs) << "the test set is too easy: a plain sum would pass";
}

TEST(ExactSum, WordsRoundTrip) {
  ExactSum s;
  for (int k = 0; k < 100; ++k) s.add(k * 0.37 - 11.0);
  std::array<std::int64_t, ExactSum::kWords> words{};
  s.to_words(words);
  ExactSum t;
  t.from_words(words, 0.0);
  EXPECT_EQ(t.value(), s.value());
}

}  // namespace parallel_exact_sum_test
}  // namespace
