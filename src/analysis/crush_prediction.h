#pragma once
// The paper's crush prediction at peak stress (Van Lew et al. 2015 §3.3, Table 1): every pebble
// gets a lab strain energy at crush W drawn from its distribution; each of its contacts has a
// critical force F_c = C E*^(2/5) R*^(1/5) W_b^(3/5) (Eq. 7) from that contact's E* and R*, with
// W_b = W ("total", the paper) or W/2 ("half": the lab test loads the pebble through two
// contacts); the pebble is predicted crushed when a contact force exceeds its critical force (for
// equal E* and R*, when its largest contact force does). The draw is repeated so that the crushed
// percentage comes with a mean and a standard deviation.
#include <cstdint>
#include <vector>

#include "analysis/bed_sample.h"
#include "physics/crush_criterion.h"
#include "stats/weibull.h"

namespace pebbledem::analysis {

struct CrushPrediction {
  std::size_t pebbles = 0;
  std::size_t draws = 0;
  double mean_crushed_percent = 0;
  double sd_crushed_percent = 0;
  double min_crushed_percent = 0, max_crushed_percent = 0;
  std::vector<double> crushed_percent_per_draw;
  physics::LabEnergyPerContact convention = physics::LabEnergyPerContact::total;
};

// `contacts` are the touching contacts at peak (pebble ids in [0, pebbles)); W is drawn per pebble
// and per draw from `strength` with a stream seeded by `seed`.
CrushPrediction predict_crushing(const std::vector<ContactRecord>& contacts, std::size_t pebbles,
                                 const stats::Weibull& strength, physics::LabEnergyPerContact convention,
                                 std::size_t draws, std::uint64_t seed);

// For one set of per-pebble energies: which pebbles' contacts exceed their critical force.
std::vector<bool> crushed_pebbles(const std::vector<ContactRecord>& contacts, const std::vector<double>& strain_energy_J,
                                  physics::LabEnergyPerContact convention);

}  // namespace pebbledem::analysis
