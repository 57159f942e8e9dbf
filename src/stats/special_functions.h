#pragma once
// Special functions the statistics need and the C++ standard library lacks.
namespace pebbledem::stats {

// Regularized lower incomplete gamma function P(a, x) = gamma(a, x) / Gamma(a), for a > 0, x >= 0.
// Series for x < a + 1, Lentz continued fraction otherwise (Numerical Recipes 6.2); relative
// accuracy about 1e-14. Used for the Weibull conditional means of the equal-probability classes.
double regularized_lower_gamma(double a, double x);

}  // namespace pebbledem::stats
