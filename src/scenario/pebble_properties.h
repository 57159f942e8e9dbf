#pragma once
// Per-pebble radius, Young's modulus and crush strain energy, drawn from the configuration's
// distributions with explicit random streams (Van Lew et al. 2015 §3.4; issue 4 for the options
// beyond the paper). Knows nothing of the engine.
#include <string>
#include <vector>

#include "scenario/config.h"
#include "stats/random_stream.h"
#include "stats/weibull.h"

namespace pebbledem::scenario {

// Radii: constant, or Gaussian (mean R, sigma; the paper's R/15) cut at +-3 sigma and at > 0.
std::vector<double> draw_radii(const BedConfig& bed, std::size_t n, stats::RandomStream& random);

struct ModulusAssignment {
  std::vector<double> E_Pa;            // per pebble
  std::vector<double> class_values_Pa; // the N class moduli (classes only)
  stats::Weibull weibull_E{0, 0};      // the untruncated distribution of E [Pa] (not constant)
  double truncated_mass = 0;           // probability mass above truncate_kappa * E_bulk, removed
  double realised_mean_Pa = 0;         // mean of the assigned moduli
  std::string description;
};

// The Weibull distribution of E implied by the config (shape with scale or mean, or a fit summary).
stats::Weibull modulus_distribution(const RunConfig& config);

// Constant (set A); N equal-probability classes of the (truncated) Weibull, each represented by
// its conditional mean and assigned at random (set B); or one value per pebble by inversion.
ModulusAssignment assign_moduli(const RunConfig& config, std::size_t n, stats::RandomStream& random);

// The Weibull distribution of the lab strain energy at crush W [J] (parameters or a fit summary).
stats::Weibull strength_distribution(const StrengthConfig& strength, const std::string& material_preset);

// Reads a `pebbledem fit` summary.json: the Weibull of kappa (shape, scale) or of the strain energy
// (shape, scale in J). Throws InputError naming the file and key for a missing/invalid entry or a
// material other than `expected_material`.
stats::Weibull read_fit_distribution(const std::string& path, const std::string& quantity,
                                     const std::string& expected_material);

}  // namespace pebbledem::scenario
