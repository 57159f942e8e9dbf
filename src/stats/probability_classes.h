#pragma once
// Equal-probability classes of a fitted distribution: the paper's set B beds use ten pebble types,
// each standing for one tenth of the kappa distribution. Each class is represented by its
// conditional mean, so that the types reproduce the distribution's mean exactly.
#include <vector>

#include "stats/weibull.h"

namespace pebbledem::stats {

struct ProbabilityClass {
  int index;              // 0-based
  double probability;     // 1/N
  double lower;           // quantile((index)/N)
  double upper;           // quantile((index+1)/N); +inf for the last class
  double representative;  // E[X | lower < X <= upper]
};

// Throws std::invalid_argument for count < 1.
std::vector<ProbabilityClass> equal_probability_classes(const Weibull& distribution, int count);

}  // namespace pebbledem::stats
