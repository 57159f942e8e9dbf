#pragma once
// Batch statistics of a fit: two-parameter Weibull maximum-likelihood fits of kappa, of the strain
// energy and of the crush force, each with the sample mean and sd and a Kolmogorov-Smirnov test,
// and the kappa distribution cut into equal-probability classes for the DEM beds.
#include <optional>
#include <string>
#include <vector>

#include "crushtest/pebble_analysis.h"
#include "stats/kolmogorov_smirnov.h"
#include "stats/probability_classes.h"
#include "stats/weibull.h"

namespace pebbledem::crushtest {

struct DistributionSummary {
  std::size_t n = 0;
  double mean = 0.0, sd = 0.0, median = 0.0, min = 0.0, max = 0.0;
  std::optional<stats::WeibullFit> weibull;  // absent with fewer than two distinct positive values
  std::optional<stats::KsResult> ks;
  std::vector<stats::ProbabilityClass> classes;
  std::string note;                          // why the Weibull fit is absent, if it is
};

DistributionSummary summarise_distribution(const std::vector<double>& values, int classes);

struct BatchStatistics {
  std::vector<std::size_t> included;   // indices into the fitted pebbles used for the statistics
  std::vector<std::size_t> left_out;   // flagged pebbles left out (--exclude-flagged), or kappa not finite
  DistributionSummary kappa, E_GPa, strain_energy_J, crush_force_N, bed_critical_force_N;
};

// Flagged pebbles are left out when exclude_flagged is set; a pebble whose kappa is not finite
// (stiffer than the anvil) is always left out of the kappa statistics, and counted.
BatchStatistics batch_statistics(const std::vector<PebbleFit>& fitted, bool exclude_flagged, int classes);

}  // namespace pebbledem::crushtest
