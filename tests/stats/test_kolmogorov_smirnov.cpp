// Kolmogorov-Smirnov statistic and the exact Kolmogorov distribution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "stats/kolmogorov_smirnov.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace stats_kolmogorov_smirnov_test {

using namespace pebbledem::stats;

TEST(KolmogorovSmirnov, StatisticOfAHandWorkedSample) {
  // {0.1, 0.4, 0.7} against U(0, 1): the largest gap is 1 - 0.7 = 0.3 (just after the last point).
  const std::vector<double> sample{0.7, 0.1, 0.4};
  EXPECT_NEAR(ks_statistic(sample, [](double x) { return x; }), 0.3, 1e-15);
}

TEST(KolmogorovSmirnov, ExactDistributionAgainstPublishedValues) {
  // Marsaglia, Tsang & Wang (2003), abstract: K(10, 0.274) = 0.6284796154565043 (to 1e-14).
  EXPECT_NEAR(kolmogorov_cdf(10, 0.274), 0.6284796154565043, 1e-14);
  // n = 1: D = max(U, 1 - U), so P(D < d) = 2d - 1 exactly.
  EXPECT_NEAR(kolmogorov_cdf(1, 0.7), 0.4, 1e-14);
  // Tables of critical values: n = 20, alpha = 0.05 gives D = 0.29408 (to the 5 digits printed).
  EXPECT_NEAR(1.0 - kolmogorov_cdf(20, 0.29408), 0.05, 2e-5);
  // The limit law: Q(1.3581) = 0.05 and Q(1.6276) = 0.01 (the asymptotic critical values, 4 digits).
  EXPECT_NEAR(kolmogorov_limit_survival(1.3581), 0.05, 1e-4);
  EXPECT_NEAR(kolmogorov_limit_survival(1.6276), 0.01, 1e-4);
  // The two series of the limit law meet smoothly at x = 0.3 (to 1e-9).
  EXPECT_NEAR(kolmogorov_limit_survival(0.2999999), kolmogorov_limit_survival(0.3000001), 1e-9);
  // The switch to the corrected limit law at n = 2000 is seamless to 1e-4.
  EXPECT_NEAR(kolmogorov_cdf(2000, 0.03), kolmogorov_cdf(2001, 0.03), 1e-4);
  EXPECT_EQ(kolmogorov_cdf(5, 0.05), 0.0);  // D_n >= 1/(2n)
  EXPECT_EQ(kolmogorov_cdf(5, 1.0), 1.0);
}

TEST(KolmogorovSmirnov, PValueMatchesMonteCarlo) {
  // 40000 samples of 15 uniforms: the fraction with D >= 0.25 matches the exact p-value within
  // 4 binomial standard errors (sqrt(p(1-p)/40000) ~ 0.0022 at p ~ 0.27).
  RandomStream random(11);
  const int n = 15, reps = 40000;
  const double d = 0.25;
  int exceed = 0;
  for (int r = 0; r < reps; ++r) {
    std::vector<double> x(n);
    for (auto& v : x) v = random.uniform();
    if (ks_statistic(x, [](double u) { return u; }) >= d) ++exceed;
  }
  const double p = 1.0 - kolmogorov_cdf(n, d);
  EXPECT_NEAR(static_cast<double>(exceed) / reps, p, 4.0 * std::sqrt(p * (1 - p) / reps));
}

TEST(KolmogorovSmirnov, TestRejectsTheWrongLaw) {
  // 200 draws from U(0, 1) tested against U(0, 1) (accepted) and against U(0, 0.8) (rejected:
  // D >= 0.2 - sampling noise, p far below 1e-3).
  RandomStream random(5);
  std::vector<double> x(200);
  for (auto& v : x) v = random.uniform();
  EXPECT_GT(ks_test(x, [](double u) { return u; }).p_value, 0.01);
  const KsResult wrong = ks_test(x, [](double u) { return std::min(1.0, u / 0.8); });
  EXPECT_GT(wrong.statistic, 0.15);
  EXPECT_LT(wrong.p_value, 1e-3);
}

}  // namespace stats_kolmogorov_smirnov_test
}  // namespace
