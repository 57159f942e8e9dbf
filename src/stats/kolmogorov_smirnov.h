#pragma once
// One-sample Kolmogorov-Smirnov test of a sample against a continuous distribution.
#include <functional>
#include <span>

namespace pebbledem::stats {

struct KsResult {
  double statistic;  // D = sup |F_n(x) - F(x)|
  double p_value;    // P(D_n >= D) under the null hypothesis
};

// D_n for the sample against the CDF.
double ks_statistic(std::span<const double> sample, const std::function<double(double)>& cdf);

// P(D_n < d), the exact Kolmogorov distribution by Marsaglia, Tsang and Wang (2003, J. Stat.
// Softw. 8(18)) for n <= 2000; beyond, the limit distribution with Stephens' (1970) correction.
double kolmogorov_cdf(int n, double d);

// The limit distribution Q(x) = P(sqrt(n) D_n > x) = 2 sum_k (-1)^(k-1) exp(-2 k^2 x^2).
double kolmogorov_limit_survival(double x);

// D and p = 1 - kolmogorov_cdf(n, D). When the distribution's parameters were fitted to the same
// sample, this p is conservative (too large), as for every textbook KS test of a fitted law.
KsResult ks_test(std::span<const double> sample, const std::function<double(double)>& cdf);

}  // namespace pebbledem::stats
