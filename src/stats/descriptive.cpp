#include "stats/descriptive.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace pebbledem::stats {

double mean(std::span<const double> values) {
  if (values.empty()) throw std::invalid_argument("mean of an empty sample");
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double sample_sd(std::span<const double> values) {
  if (values.size() < 2) return 0.0;
  const double m = mean(values);
  double sum = 0.0;
  for (double v : values) sum += (v - m) * (v - m);
  return std::sqrt(sum / static_cast<double>(values.size() - 1));
}

double empirical_quantile(std::span<const double> values, double probability) {
  if (values.empty()) throw std::invalid_argument("quantile of an empty sample");
  if (!(probability >= 0.0 && probability <= 1.0)) throw std::invalid_argument("quantile probability outside [0, 1]");
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const double position = probability * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

double median(std::span<const double> values) { return empirical_quantile(values, 0.5); }

}  // namespace pebbledem::stats
