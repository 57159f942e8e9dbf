#include "crushtest/batch_statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stats/descriptive.h"

namespace pebbledem::crushtest {

DistributionSummary summarise_distribution(const std::vector<double>& values, int classes) {
  DistributionSummary summary;
  summary.n = values.size();
  if (values.empty()) {
    summary.note = "no values";
    return summary;
  }
  summary.mean = stats::mean(values);
  summary.sd = stats::sample_sd(values);
  summary.median = stats::median(values);
  summary.min = *std::min_element(values.begin(), values.end());
  summary.max = *std::max_element(values.begin(), values.end());
  try {
    summary.weibull = stats::fit_weibull_mle(values);
    const stats::Weibull law = summary.weibull->distribution;
    summary.ks = stats::ks_test(values, [&](double x) { return law.cdf(x); });
    if (classes > 0) summary.classes = stats::equal_probability_classes(law, classes);
  } catch (const std::invalid_argument& e) {
    summary.note = std::string("no Weibull fit: ") + e.what();
  }
  return summary;
}

BatchStatistics batch_statistics(const std::vector<PebbleFit>& fitted, bool exclude_flagged, int classes) {
  BatchStatistics statistics;
  for (std::size_t i = 0; i < fitted.size(); ++i) {
    const bool usable = std::isfinite(fitted[i].kappa) && fitted[i].kappa > 0.0;
    if (!usable || (exclude_flagged && fitted[i].flagged())) statistics.left_out.push_back(i);
    else statistics.included.push_back(i);
  }
  std::vector<double> kappa, modulus, energy, force, critical;
  for (std::size_t i : statistics.included) {
    const PebbleFit& p = fitted[i];
    kappa.push_back(p.kappa);
    modulus.push_back(p.E_pebble_Pa * 1e-9);
    if (p.strain_energy_J > 0.0) energy.push_back(p.strain_energy_J);
    force.push_back(p.crush_force_N);
    if (std::isfinite(p.bed_critical_force_N)) critical.push_back(p.bed_critical_force_N);
  }
  statistics.kappa = summarise_distribution(kappa, classes);
  statistics.E_GPa = summarise_distribution(modulus, 0);
  statistics.strain_energy_J = summarise_distribution(energy, classes);
  statistics.crush_force_N = summarise_distribution(force, 0);
  statistics.bed_critical_force_N = summarise_distribution(critical, 0);
  return statistics;
}

}  // namespace pebbledem::crushtest
