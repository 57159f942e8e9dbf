#include "stats/probability_classes.h"

#include <stdexcept>

namespace pebbledem::stats {

std::vector<ProbabilityClass> equal_probability_classes(const Weibull& distribution, int count) {
  if (count < 1) throw std::invalid_argument("equal_probability_classes: needs at least one class");
  std::vector<ProbabilityClass> classes;
  classes.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double p_low = static_cast<double>(i) / count;
    const double p_high = (i + 1 == count) ? 1.0 : static_cast<double>(i + 1) / count;
    classes.push_back({i, p_high - p_low, distribution.quantile(p_low), distribution.quantile(p_high),
                       distribution.conditional_mean(p_low, p_high)});
  }
  return classes;
}

}  // namespace pebbledem::stats
