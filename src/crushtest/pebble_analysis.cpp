#include "crushtest/pebble_analysis.h"

#include <algorithm>
#include <cmath>

#include "crushtest/strain_energy.h"
#include "physics/hertz.h"

namespace pebbledem::crushtest {

std::string PebbleFit::flag_text() const {
  std::string text;
  for (const auto& flag : flags) text += (text.empty() ? "" : ";") + flag;
  return text;
}

PebbleFit analyse_pebble(const CrushCurve& curve, const AnalysisSettings& settings) {
  const double nu_p = settings.material.poisson_ratio;
  const double E_bulk = settings.material.E_bulk_Pa;
  const physics::ElasticSolid anvil = settings.anvil;

  PebbleFit fit;
  fit.pebble = curve.pebble;
  fit.source = curve.source;
  fit.diameter_m = curve.diameter_m;
  fit.samples = curve.size();
  fit.machine = curve.machine;
  fit.landmarks = find_landmarks(curve, settings.landmarks);
  fit.hertz = fit_hertz_least_squares(curve, fit.landmarks);
  fit.power_law = fit_power_law(curve, fit.hertz);

  if (settings.method == FitMethod::scan) {
    const auto e_star_of_kappa = [&](double kappa) {
      return physics::effective_modulus(kappa * E_bulk, nu_p, anvil.E_Pa, anvil.poisson_ratio);
    };
    fit.scan = scan_kappa(curve, fit.landmarks, e_star_of_kappa, settings.scan);
    fit.contact_offset_m = fit.scan->contact_offset_m;
    fit.E_star_Pa = fit.scan->E_star_Pa;
    fit.E_pebble_Pa = fit.scan->kappa * E_bulk;
    fit.kappa = fit.scan->kappa;
    fit.r2 = fit.scan->r2;
    if (fit.scan->at_upper_limit) fit.flags.push_back(kFlagScanLimit);
  } else {
    fit.contact_offset_m = fit.hertz.contact_offset_m;
    fit.E_star_Pa = fit.hertz.E_star_Pa;
    // Eq. 3 through the anvil: 1/E* = (1 - nu_p^2)/E_p + (1 - nu_a^2)/E_a.
    fit.E_pebble_Pa = physics::pebble_modulus_from_effective(fit.E_star_Pa, nu_p, anvil.E_Pa, anvil.poisson_ratio);
    fit.kappa = fit.E_pebble_Pa / E_bulk;
    fit.r2 = fit.hertz.r2;
  }

  const std::size_t crush = fit.landmarks.crush;
  fit.crush_force_N = curve.force_N[crush];
  fit.crush_travel_m = curve.travel_m[crush] - fit.contact_offset_m;
  // W from where the force starts: the fitted contact, or the start of the load when a seating
  // phase carried force before the Hertz contact (that work was done on the pebble too).
  const double energy_from = std::min(fit.contact_offset_m, curve.travel_m[fit.landmarks.load_start]);
  fit.strain_energy_J = strain_energy_to_crush(curve, energy_from, crush);
  // A record that starts in contact: add the Hertz energy below its first force (the pre-load).
  if (energy_from < curve.travel_m.front())
    fit.strain_energy_J += hertz_energy_below(curve.force_N.front(), fit.E_star_Pa * std::sqrt(curve.diameter_m) / 3.0);
  if (std::isfinite(fit.E_pebble_Pa)) {
    // Eq. 7 for the bed contact of two identical pebbles: E*_B from the pebble's own modulus,
    // R*_B = R/2 = d/4, and the lab energy per the chosen convention.
    const double E_star_bed = physics::effective_modulus(fit.E_pebble_Pa, nu_p, fit.E_pebble_Pa, nu_p);
    const double R_star_bed = curve.diameter_m / 4.0;
    fit.bed_critical_force_N = physics::critical_contact_force(
        E_star_bed, R_star_bed, physics::bed_contact_energy(fit.strain_energy_J, settings.energy_per_contact));
  } else {
    fit.bed_critical_force_N = std::nan("");
  }

  // Seating: a pebble that settles or rotates under a small load spends a long travel at low
  // force before its elastic rise. Measured on the data alone (the fit would bend to hide it): the
  // travel from the start of the load until the force first reaches a quarter of the crush force,
  // as a fraction of the travel from the start of the load to the crush. Hertz from the contact
  // gives 0.25^(2/3) = 0.40, less when the record starts under a pre-load or after the threshold.
  {
    const std::size_t start = fit.landmarks.load_start;
    const double loaded_travel = curve.travel_m[crush] - curve.travel_m[start];
    std::size_t quarter = start;
    while (quarter < crush && curve.force_N[quarter] < 0.25 * fit.crush_force_N) ++quarter;
    fit.seating_fraction = loaded_travel > 0.0 ? std::max(0.0, curve.travel_m[quarter] - curve.travel_m[start]) / loaded_travel : 0.0;
  }

  if (!std::isfinite(fit.E_pebble_Pa)) fit.flags.push_back(kFlagStifferThanAnvil);
  if (fit.kappa > 1.0) fit.flags.push_back(kFlagKappaAbove1);
  if (fit.r2 < settings.min_r2) fit.flags.push_back(kFlagPoorFit);
  if (fit.power_law.exponent < settings.min_exponent || fit.power_law.exponent > settings.max_exponent)
    fit.flags.push_back(kFlagNonHertzian);
  if (fit.seating_fraction > settings.max_seating_fraction) fit.flags.push_back(kFlagLongSeating);
  if (settings.force_limit_N && fit.crush_force_N >= *settings.force_limit_N) fit.flags.push_back(kFlagForceLimit);
  return fit;
}

}  // namespace pebbledem::crushtest
