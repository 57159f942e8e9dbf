#include "analysis/crush_prediction.h"

#include <algorithm>
#include <cmath>

#include "stats/random_stream.h"

namespace pebbledem::analysis {

std::vector<bool> crushed_pebbles(const std::vector<ContactRecord>& contacts, const std::vector<double>& W,
                                  physics::LabEnergyPerContact convention) {
  std::vector<bool> crushed(W.size(), false);
  const auto check = [&](std::size_t pebble, const ContactRecord& c) {
    if (pebble >= W.size() || crushed[pebble] || !(W[pebble] > 0)) return;
    const double critical = physics::critical_contact_force(c.E_star_Pa, c.R_star_m, physics::bed_contact_energy(W[pebble], convention));
    if (c.normal_force_N > critical) crushed[pebble] = true;
  };
  for (const auto& c : contacts) {
    check(c.i, c);
    if (c.j >= 0) check(static_cast<std::size_t>(c.j), c);
  }
  return crushed;
}

CrushPrediction predict_crushing(const std::vector<ContactRecord>& contacts, std::size_t pebbles,
                                 const stats::Weibull& strength, physics::LabEnergyPerContact convention,
                                 std::size_t draws, std::uint64_t seed) {
  CrushPrediction p;
  p.pebbles = pebbles;
  p.draws = draws;
  p.convention = convention;
  stats::RandomStream random(seed, 7);
  std::vector<double> W(pebbles);
  for (std::size_t d = 0; d < draws; ++d) {
    for (auto& w : W) w = strength.sample(random);
    const auto crushed = crushed_pebbles(contacts, W, convention);
    const auto count = static_cast<double>(std::count(crushed.begin(), crushed.end(), true));
    p.crushed_percent_per_draw.push_back(pebbles ? 100.0 * count / static_cast<double>(pebbles) : 0.0);
  }
  if (draws) {
    double sum = 0, sum2 = 0;
    for (double v : p.crushed_percent_per_draw) sum += v, sum2 += v * v;
    p.mean_crushed_percent = sum / static_cast<double>(draws);
    p.sd_crushed_percent = draws > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / static_cast<double>(draws)) / static_cast<double>(draws - 1))) : 0.0;
    p.min_crushed_percent = *std::min_element(p.crushed_percent_per_draw.begin(), p.crushed_percent_per_draw.end());
    p.max_crushed_percent = *std::max_element(p.crushed_percent_per_draw.begin(), p.crushed_percent_per_draw.end());
  }
  return p;
}

}  // namespace pebbledem::analysis
