// Descriptive statistics and the incomplete gamma function.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "stats/descriptive.h"
#include "stats/special_functions.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace stats_descriptive_and_special_test {

using namespace pebbledem::stats;

TEST(Descriptive, KnownValues) {
  const std::vector<double> x{2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(mean(x), 5.0);
  EXPECT_NEAR(sample_sd(x), std::sqrt(32.0 / 7.0), 1e-14);  // sum of squares 32, n - 1 = 7
  EXPECT_DOUBLE_EQ(median(x), 4.5);
  EXPECT_DOUBLE_EQ(median(std::vector<double>{3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(empirical_quantile(x, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(empirical_quantile(x, 1.0), 9.0);
  EXPECT_DOUBLE_EQ(empirical_quantile(x, 0.25), 4.0);  // position 1.75 between 4 and 4
  EXPECT_DOUBLE_EQ(sample_sd(std::vector<double>{3.0}), 0.0);
  EXPECT_THROW(mean(std::vector<double>{}), std::invalid_argument);
}

TEST(SpecialFunctions, RegularizedLowerGammaClosedForms) {
  // P(1, x) = 1 - exp(-x); P(1/2, x) = erf(sqrt(x)); P(3, x) = 1 - exp(-x)(1 + x + x^2/2). Points on
  // both sides of x = a + 1 exercise the series and the continued fraction; tolerance 1e-13.
  for (double x : {0.01, 0.5, 1.9, 2.1, 7.0, 30.0}) {
    EXPECT_NEAR(regularized_lower_gamma(1.0, x), 1.0 - std::exp(-x), 1e-13) << x;
    EXPECT_NEAR(regularized_lower_gamma(0.5, x), std::erf(std::sqrt(x)), 1e-13) << x;
    EXPECT_NEAR(regularized_lower_gamma(3.0, x), 1.0 - std::exp(-x) * (1 + x + x * x / 2), 1e-13) << x;
  }
  EXPECT_EQ(regularized_lower_gamma(2.0, 0.0), 0.0);
  EXPECT_EQ(regularized_lower_gamma(2.0, INFINITY), 1.0);
  EXPECT_THROW(regularized_lower_gamma(0.0, 1.0), std::invalid_argument);
}

}  // namespace stats_descriptive_and_special_test
}  // namespace
