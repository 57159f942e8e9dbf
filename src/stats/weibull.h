#pragma once
// The two-parameter Weibull distribution, f(x) = (k/lambda) (x/lambda)^(k-1) exp(-(x/lambda)^k),
// and its maximum-likelihood fit. The paper models the per-pebble softening kappa and the strain
// energy at crush with it; the DEM beds of a later issue draw per-pebble values with sample().
#include <span>

#include "stats/random_stream.h"

namespace pebbledem::stats {

struct Weibull {
  double shape;  // k (the Weibull modulus m of the strength literature)
  double scale;  // lambda, in the unit of the variable

  double pdf(double x) const;
  double cdf(double x) const;
  double quantile(double probability) const;  // inverse CDF on [0, 1)
  double mean() const;                         // lambda Gamma(1 + 1/k)
  double sd() const;                           // lambda sqrt(Gamma(1 + 2/k) - Gamma(1 + 1/k)^2)
  // E[X | quantile(p_low) < X <= quantile(p_high)]: the representative of a probability class.
  double conditional_mean(double p_low, double p_high) const;
  // One draw by inversion of the CDF: portable, a single uniform per draw.
  double sample(RandomStream& random) const;
};

struct WeibullFit {
  Weibull distribution;
  // Asymptotic standard errors from the expected Fisher information:
  // se(k) = k sqrt(6/(pi^2 n)) = 0.780 k/sqrt(n), se(lambda) = 1.053 lambda/(k sqrt(n)).
  double shape_se;
  double scale_se;
  int iterations;
};

// Maximum-likelihood fit. Solves sum(x^k ln x)/sum(x^k) - 1/k - mean(ln x) = 0 for k (monotone in
// k, so a safeguarded Newton iteration always converges), then lambda = (mean x^k)^(1/k).
// Throws std::invalid_argument for fewer than two values, non-positive or non-finite values, or a
// sample whose values are all equal (the shape would be infinite).
WeibullFit fit_weibull_mle(std::span<const double> values);

}  // namespace pebbledem::stats
