#pragma once
// Descriptive statistics of a sample: small pure functions on a span of values.
#include <span>

namespace pebbledem::stats {

double mean(std::span<const double> values);
// Sample standard deviation with Bessel's correction (n - 1); 0 for fewer than two values.
double sample_sd(std::span<const double> values);
// Median (mean of the two middle values for an even count). Throws for an empty sample.
double median(std::span<const double> values);
// Empirical quantile by linear interpolation between order statistics (type 7, as R and NumPy).
double empirical_quantile(std::span<const double> values, double probability);

}  // namespace pebbledem::stats
