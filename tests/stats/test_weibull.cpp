// Weibull distribution and its maximum-likelihood fit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "stats/descriptive.h"
#include "stats/random_stream.h"
#include "stats/weibull.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace stats_weibull_test {

using namespace pebbledem::stats;

namespace {
// Simpson's rule on [a, b] with n (even) intervals.
template <class F>
double simpson(F f, double a, double b, int n = 20000) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += f(a + i * h) * (i % 2 ? 4.0 : 2.0);
  return sum * h / 3.0;
}

double log_likelihood(const std::vector<double>& x, double k, double lambda) {
  double sum = 0.0;
  for (double v : x) sum += std::log(Weibull{k, lambda}.pdf(v));
  return sum;
}
}  // namespace

TEST(Weibull, ClosedFormsOfSpecialCases) {
  // k = 1 is the exponential law (mean = sd = lambda); k = 2 the Rayleigh law (mean lambda sqrt(pi)/2).
  // Tolerance 1e-12: these are closed forms evaluated in double precision.
  const Weibull exponential{1.0, 2.5};
  EXPECT_NEAR(exponential.mean(), 2.5, 1e-12);
  EXPECT_NEAR(exponential.sd(), 2.5, 1e-12);
  EXPECT_NEAR(exponential.cdf(2.5), 1.0 - std::exp(-1.0), 1e-12);
  const Weibull rayleigh{2.0, 1.0};
  EXPECT_NEAR(rayleigh.mean(), std::sqrt(std::numbers::pi) / 2.0, 1e-12);
  EXPECT_NEAR(rayleigh.sd(), std::sqrt(1.0 - std::numbers::pi / 4.0), 1e-12);
  EXPECT_NEAR(rayleigh.pdf(1.0), 2.0 * std::exp(-1.0), 1e-12);
}

TEST(Weibull, PdfIntegratesToCdfAndQuantileInvertsIt) {
  const Weibull law{3.4, 0.66};
  // Simpson with 20000 intervals on a smooth density: error far below 1e-9.
  EXPECT_NEAR(simpson([&](double x) { return law.pdf(x); }, 0.0, 0.5), law.cdf(0.5), 1e-9);
  EXPECT_NEAR(simpson([&](double x) { return law.pdf(x); }, 0.0, 5.0), 1.0, 1e-9);
  EXPECT_NEAR(simpson([&](double x) { return x * law.pdf(x); }, 0.0, 5.0), law.mean(), 1e-9);
  for (double p : {0.001, 0.1, 0.5, 0.9, 0.999}) EXPECT_NEAR(law.cdf(law.quantile(p)), p, 1e-13);
  EXPECT_TRUE(std::isinf(law.quantile(1.0)));
  EXPECT_THROW(law.quantile(1.5), std::invalid_argument);
}

TEST(Weibull, ConditionalMeanMatchesNumericalIntegration) {
  const Weibull law{1.6, 54.7};
  const double lo = law.quantile(0.3), hi = law.quantile(0.4);
  const double numeric = simpson([&](double x) { return x * law.pdf(x); }, lo, hi) / 0.1;
  EXPECT_NEAR(law.conditional_mean(0.3, 0.4), numeric, 1e-8 * numeric);  // both near double precision
  EXPECT_NEAR(law.conditional_mean(0.0, 1.0), law.mean(), 1e-10 * law.mean());
  EXPECT_GT(law.conditional_mean(0.9, 1.0), law.quantile(0.9));
}

TEST(Weibull, SamplesFollowTheDistribution) {
  // 100000 draws: the sample mean is within 4 standard errors of the mean, the sample median
  // within 1 % of the median, and the draws are reproducible from the seed.
  const Weibull law{2.81, 23.5e-6};
  RandomStream a(42), b(42);
  std::vector<double> draws;
  for (int i = 0; i < 100000; ++i) draws.push_back(law.sample(a));
  EXPECT_NEAR(mean(draws), law.mean(), 4.0 * law.sd() / std::sqrt(100000.0));
  EXPECT_NEAR(median(draws), law.quantile(0.5), 0.01 * law.quantile(0.5));
  EXPECT_EQ(law.sample(b), draws.front());
}

TEST(WeibullMle, MaximisesTheLikelihood) {
  // At the MLE both score equations vanish: the log-likelihood is flat to first order and lower
  // at every nearby point. Central differences of step 1e-5 (relative) resolve a score of 1e-6.
  const std::vector<double> x{1.2, 2.3, 0.8, 3.1, 1.9, 2.2, 1.5, 2.8};
  const WeibullFit fit = fit_weibull_mle(x);
  const double k = fit.distribution.shape, l = fit.distribution.scale;
  const double h = 1e-5;
  const double dk = (log_likelihood(x, k * (1 + h), l) - log_likelihood(x, k * (1 - h), l)) / (2 * h * k);
  const double dl = (log_likelihood(x, k, l * (1 + h)) - log_likelihood(x, k, l * (1 - h))) / (2 * h * l);
  EXPECT_NEAR(dk, 0.0, 1e-5);
  EXPECT_NEAR(dl, 0.0, 1e-5);
  const double best = log_likelihood(x, k, l);
  for (double fk : {0.98, 1.02})
    for (double fl : {0.98, 1.0, 1.02}) EXPECT_LT(log_likelihood(x, k * fk, l * fl), best);
  // Scale-free: fitting x * 1e-6 gives the same shape and 1e-6 times the scale (to 1e-10).
  std::vector<double> scaled;
  for (double v : x) scaled.push_back(v * 1e-6);
  const WeibullFit small = fit_weibull_mle(scaled);
  EXPECT_NEAR(small.distribution.shape, k, 1e-10 * k);
  EXPECT_NEAR(small.distribution.scale, l * 1e-6, 1e-10 * l * 1e-6);
  EXPECT_LT(fit.iterations, 30);
}

TEST(WeibullMle, RecoversTheParametersWithinSamplingError) {
  // n = 2000 draws of Weibull(3.4, 0.66): the estimates lie within 3 of their asymptotic standard
  // errors (se(k) = 0.78 k / sqrt(n) = 0.059, se(lambda) = 1.053 lambda / (k sqrt(n)) = 0.0046).
  const Weibull truth{3.4, 0.66};
  RandomStream random(2024);
  std::vector<double> draws;
  for (int i = 0; i < 2000; ++i) draws.push_back(truth.sample(random));
  const WeibullFit fit = fit_weibull_mle(draws);
  EXPECT_NEAR(fit.shape_se, 0.7797 * fit.distribution.shape / std::sqrt(2000.0), 1e-3 * fit.shape_se);
  EXPECT_NEAR(fit.scale_se, 1.0533 * fit.distribution.scale / (fit.distribution.shape * std::sqrt(2000.0)), 1e-3 * fit.scale_se);
  EXPECT_NEAR(fit.distribution.shape, truth.shape, 3.0 * fit.shape_se);
  EXPECT_NEAR(fit.distribution.scale, truth.scale, 3.0 * fit.scale_se);
}

TEST(WeibullMle, RefusesSamplesWithoutAFit) {
  EXPECT_THROW(fit_weibull_mle(std::vector<double>{1.0}), std::invalid_argument);
  EXPECT_THROW(fit_weibull_mle(std::vector<double>{1.0, -2.0}), std::invalid_argument);
  EXPECT_THROW(fit_weibull_mle(std::vector<double>{1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(fit_weibull_mle(std::vector<double>{2.0, 2.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(fit_weibull_mle(std::vector<double>{1.0, INFINITY}), std::invalid_argument);
}

}  // namespace stats_weibull_test
}  // namespace
