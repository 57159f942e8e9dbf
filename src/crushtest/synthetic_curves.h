#pragma once
// Synthetic single-pebble crush tests drawn from given distributions: a Hertzian pebble (Eq. 2)
// with a run-in of force noise around zero (or a pre-load), Gaussian force noise, and at the crush
// either an abrupt drop followed by rubble or a record that ends at the peak (as Zwick exports
// do). The example data and the round-trip tests come from here.
#include <cstdint>
#include <string>
#include <vector>

#include "crushtest/crush_curve.h"
#include "physics/materials.h"
#include "stats/weibull.h"

namespace pebbledem::crushtest {

struct SyntheticSettings {
  int count = 40;
  physics::Material material;                              // E_bulk, nu
  physics::ElasticSolid anvil = physics::kHardenedSteelAnvil;
  stats::Weibull kappa{3.4, 0.66};                         // Li4SiO4 (physics notes 1.3, 4 soft outliers excluded)
  stats::Weibull strain_energy_J{2.81, 23.5e-6};           // Li4SiO4 0.5 mm (physics notes 9.1)
  double diameter_mean_m = 0.5e-3;
  double diameter_sd_m = 0.03e-3;
  double noise_fraction = 0.01;      // force noise sd as a fraction of each pebble's crush force
  int points_to_crush = 500;         // samples from the contact to the crush
  double run_in_fraction = 0.3;      // run-in travel before the contact, as a fraction of the crush travel
  double preload_N = 0.0;            // > 0: the record starts in contact at this force (no run-in)
  double drop_probability = 0.5;     // the record shows the drop and rubble; otherwise it ends at the peak
  std::uint64_t seed = 1;
};

struct SyntheticPebble {
  std::string id;
  double diameter_m;
  double kappa;
  double E_pebble_Pa;
  double E_star_Pa;               // pebble-anvil
  double contact_offset_m;        // travel of the contact (negative under a pre-load)
  double crush_travel_m;          // from the contact to the crush
  double crush_force_N;           // noiseless
  double strain_energy_J;         // noiseless, from the contact (Eq. 2 integrated: (2/5) F s)
  CrushCurve curve;
};

// Throws std::invalid_argument for settings that cannot make a curve (count < 1, noise < 0, ...).
std::vector<SyntheticPebble> make_synthetic_batch(const SyntheticSettings& settings);

// Long format: pebble,diameter_mm,travel_mm,force_N.
std::string synthetic_long_csv(const std::vector<SyntheticPebble>& batch);
// The truth behind each curve: pebble,diameter_mm,kappa,E_GPa,contact_offset_mm,crush_travel_mm,
// crush_force_N,strain_energy_J.
std::string synthetic_truth_csv(const std::vector<SyntheticPebble>& batch);

}  // namespace pebbledem::crushtest
