// common/exact_sum.h: the sum is exact and correctly rounded, so the same bits in any order.
// A plain running sum fails these: 1e16 + 1 - 1e16 in that order gives 0, and the shuffled sums
// of a wide-range set differ in their last bits.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "common/exact_sum.h"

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
