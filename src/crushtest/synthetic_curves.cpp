#include "crushtest/synthetic_curves.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "physics/hertz.h"
#include "stats/random_stream.h"

namespace pebbledem::crushtest {

std::vector<SyntheticPebble> make_synthetic_batch(const SyntheticSettings& s) {
  if (s.count < 1) throw std::invalid_argument("synthetic batch: count must be at least 1");
  if (!(s.noise_fraction >= 0.0)) throw std::invalid_argument("synthetic batch: noise must be >= 0");
  if (s.points_to_crush < 10) throw std::invalid_argument("synthetic batch: at least 10 points to the crush");
  if (!(s.diameter_mean_m > 0.0) || !(s.diameter_sd_m >= 0.0)) throw std::invalid_argument("synthetic batch: bad diameter distribution");
  if (!(s.run_in_fraction >= 0.0) || !(s.preload_N >= 0.0)) throw std::invalid_argument("synthetic batch: run-in and pre-load must be >= 0");
  if (!(s.kappa.shape > 0.0 && s.kappa.scale > 0.0 && s.strain_energy_J.shape > 0.0 && s.strain_energy_J.scale > 0.0))
    throw std::invalid_argument("synthetic batch: Weibull shapes and scales must be positive");

  // Separate streams per quantity, so that changing e.g. the noise leaves the pebbles' properties
  // (and hence the truth) unchanged.
  stats::RandomStream properties(s.seed, 0), noise(s.seed, 1), rubble(s.seed, 2);
  std::vector<SyntheticPebble> batch;
  for (int k = 0; k < s.count; ++k) {
    SyntheticPebble p;
    p.id = fmt::format("p{:03d}", k + 1);
    p.kappa = s.kappa.sample(properties);
    p.strain_energy_J = s.strain_energy_J.sample(properties);
    // Diameter: normal, truncated at a fifth of the mean (a pebble has a size).
    do p.diameter_m = properties.normal(s.diameter_mean_m, s.diameter_sd_m);
    while (p.diameter_m < 0.2 * s.diameter_mean_m);
    const bool shows_drop = properties.uniform() < s.drop_probability;

    p.E_pebble_Pa = p.kappa * s.material.E_bulk_Pa;
    p.E_star_Pa = physics::effective_modulus(p.E_pebble_Pa, s.material.poisson_ratio, s.anvil.E_Pa, s.anvil.poisson_ratio);
    const double A = p.E_star_Pa * std::sqrt(p.diameter_m) / 3.0;
    // W = (2/5) A u^(5/2) fixes the crush travel u_c and then the crush force.
    p.crush_travel_m = std::pow(2.5 * p.strain_energy_J / A, 0.4);
    p.crush_force_N = A * std::pow(p.crush_travel_m, 1.5);
    const double du = p.crush_travel_m / s.points_to_crush;
    const double sd = s.noise_fraction * p.crush_force_N;

    CrushCurve& c = p.curve;
    c.pebble = p.id;
    c.source = "synthetic";
    c.diameter_m = p.diameter_m;
    const auto add = [&](double travel, double force) {
      c.travel_m.push_back(travel);
      c.force_N.push_back(force);
    };
    // Under a pre-load the record starts in contact, at the overlap that carries the pre-load.
    double u_start = 0.0;
    if (s.preload_N > 0.0) {
      u_start = std::min(std::pow(s.preload_N / A, 2.0 / 3.0), 0.5 * p.crush_travel_m);
      p.contact_offset_m = -u_start;
    } else {
      const int run_in = static_cast<int>(std::lround(s.run_in_fraction * s.points_to_crush));
      p.contact_offset_m = run_in * du;
      for (int i = 0; i < run_in; ++i) add(i * du, noise.normal(0.0, sd));
    }
    // Contact to crush; the last sample is the crush point itself.
    const int first = static_cast<int>(std::ceil(u_start / du - 1e-9));
    for (int i = first; i <= s.points_to_crush; ++i) {
      const double u = i * du;
      add(p.contact_offset_m + u, A * u * std::sqrt(u) + noise.normal(0.0, sd));
    }
    const double s_crush = p.contact_offset_m + p.crush_travel_m;
    if (shows_drop) {
      // Abrupt drop to 5-30 % of the crush force, then rubble that recompacts: its force rises
      // again, sometimes above the crush force, which the "peak before the first drop" rule must
      // ignore.
      const double level = rubble.uniform(0.05, 0.3) * p.crush_force_N;
      const double final_level = rubble.uniform(0.4, 1.3) * p.crush_force_N;
      const int rubble_points = 20 + static_cast<int>(rubble.below(181));
      for (int i = 1; i <= rubble_points; ++i) {
        const double x = static_cast<double>(i) / rubble_points;
        const double f = level + (final_level - level) * x * x;
        add(s_crush + i * du, f * (1.0 + 0.05 * rubble.normal()));
      }
    } else {
      // The machine stops on the break: a sample or two just past the peak.
      const int after = static_cast<int>(rubble.below(3));
      for (int i = 1; i <= after; ++i) add(s_crush + i * du, p.crush_force_N * (1.0 - 0.003 * i) + noise.normal(0.0, sd));
    }
    batch.push_back(std::move(p));
  }
  return batch;
}

std::string synthetic_long_csv(const std::vector<SyntheticPebble>& batch) {
  std::string out = "pebble,diameter_mm,travel_mm,force_N\n";
  for (const auto& p : batch)
    for (std::size_t i = 0; i < p.curve.size(); ++i)
      out += fmt::format("{},{:.6g},{:.8g},{:.6g}\n", p.id, p.diameter_m * 1e3, p.curve.travel_m[i] * 1e3, p.curve.force_N[i]);
  return out;
}

std::string synthetic_truth_csv(const std::vector<SyntheticPebble>& batch) {
  std::string out = "pebble,diameter_mm,kappa,E_GPa,contact_offset_mm,crush_travel_mm,crush_force_N,strain_energy_J\n";
  for (const auto& p : batch)
    out += fmt::format("{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", p.id, p.diameter_m * 1e3, p.kappa, p.E_pebble_Pa * 1e-9,
                       p.contact_offset_m * 1e3, p.crush_travel_m * 1e3, p.crush_force_N, p.strain_energy_J);
  return out;
}

}  // namespace pebbledem::crushtest
