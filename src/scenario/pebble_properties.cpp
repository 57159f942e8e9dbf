#include "scenario/pebble_properties.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include "common/error.h"
#include "io/table_reader.h"
#include "stats/probability_classes.h"

namespace pebbledem::scenario {

std::vector<double> draw_radii(const BedConfig& bed, std::size_t n, stats::RandomStream& random) {
  std::vector<double> radii(n, bed.radius_m);
  if (bed.radius_distribution == RadiusDistribution::gaussian) {
    for (auto& r : radii) {
      double draw;
      do {
        draw = random.normal();
      } while (std::fabs(draw) > 3.0 || bed.radius_m + draw * bed.radius_sigma_m <= 0.0);
      r = bed.radius_m + draw * bed.radius_sigma_m;
    }
  }
  return radii;
}

stats::Weibull read_fit_distribution(const std::string& path, const std::string& quantity,
                                     const std::string& expected_material) {
  nlohmann::json summary;
  try {
    summary = nlohmann::json::parse(io::read_text_file(path, std::size_t{64} << 20));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not a valid fit summary.json: " + std::string(e.what()));
  }
  const auto fail = [&](const std::string& what) { throw InputError(path + ": " + what); };
  if (!summary.is_object()) fail("expected a JSON object (a pebbledem fit summary.json)");
  if (summary.contains("material")) {
    const auto& m = summary["material"];
    const std::string name = m.is_string() ? m.get<std::string>()
                             : (m.is_object() && m.contains("name") && m["name"].is_string()) ? m["name"].get<std::string>()
                                                                                              : "";
    if (!name.empty() && !expected_material.empty() && name != expected_material)
      fail("key 'material': the fit is for '" + name + "' but the config's material is '" + expected_material + "'");
  }
  if (!summary.contains(quantity) || !summary[quantity].is_object()) fail("missing object '" + quantity + "'");
  const auto& q = summary[quantity];
  const auto number = [&](const char* key) {
    if (!q.contains(key) || !q[key].is_number()) fail("key '" + quantity + "." + key + "': expected a number");
    const double v = q[key].get<double>();
    if (!std::isfinite(v) || v <= 0.0) fail("key '" + quantity + "." + key + "': expected a positive finite number");
    return v;
  };
  return stats::Weibull{number("weibull_shape"), number("weibull_scale")};
}

stats::Weibull modulus_distribution(const RunConfig& config) {
  const ModulusConfig& m = config.modulus;
  if (!m.from_fit.empty()) {
    const auto kappa = read_fit_distribution(m.from_fit, "kappa", config.material.preset);
    return {kappa.shape, kappa.scale * config.material.E_bulk_Pa};
  }
  if (!(m.weibull_shape > 0.0) || !std::isfinite(m.weibull_shape))
    throw InputError(config.source + ": [modulus] weibull_shape: expected a positive finite number");
  double scale = m.weibull_scale_Pa;
  if (!(scale > 0.0)) scale = m.weibull_mean_Pa / std::tgamma(1.0 + 1.0 / m.weibull_shape);
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw InputError(config.source + ": [modulus] weibull_scale or weibull_mean: expected a positive finite modulus");
  return {m.weibull_shape, scale};
}

ModulusAssignment assign_moduli(const RunConfig& config, std::size_t n, stats::RandomStream& random) {
  const ModulusConfig& m = config.modulus;
  ModulusAssignment a;
  if (m.distribution == ModulusDistribution::constant) {
    a.E_Pa.assign(n, m.E_Pa);
    a.realised_mean_Pa = m.E_Pa;
    a.description = fmt::format("constant E = {:.4g} GPa (kappa {:.3f})", m.E_Pa / 1e9, m.E_Pa / config.material.E_bulk_Pa);
    return a;
  }
  a.weibull_E = modulus_distribution(config);
  // Truncation at kappa_max: draw from the distribution conditioned on E <= kappa_max E_bulk, by
  // scaling the probabilities into [0, F(E_max)).
  const double E_max = m.truncate_kappa > 0.0 ? m.truncate_kappa * config.material.E_bulk_Pa : INFINITY;
  const double kept = std::isfinite(E_max) ? a.weibull_E.cdf(E_max) : 1.0;
  a.truncated_mass = 1.0 - kept;
  if (m.distribution == ModulusDistribution::classes) {
    const std::size_t count = std::max<std::size_t>(1, m.classes);
    for (std::size_t c = 0; c < count; ++c) {
      const double p_low = kept * static_cast<double>(c) / static_cast<double>(count);
      const double p_high = kept * static_cast<double>(c + 1) / static_cast<double>(count);
      a.class_values_Pa.push_back(a.weibull_E.conditional_mean(p_low, p_high));
    }
    // Equal numbers per class (the paper's "assigned in a discrete, random way to satisfy the
    // distribution"), shuffled so that classes are spread at random through the bed.
    a.E_Pa.resize(n);
    for (std::size_t i = 0; i < n; ++i) a.E_Pa[i] = a.class_values_Pa[i % count];
    for (std::size_t i = n; i > 1; --i) std::swap(a.E_Pa[i - 1], a.E_Pa[random.below(i)]);
  } else {
    a.E_Pa.resize(n);
    for (auto& E : a.E_Pa) E = a.weibull_E.quantile(random.uniform() * kept);
  }
  double sum = 0;
  for (double E : a.E_Pa) sum += E;
  a.realised_mean_Pa = n ? sum / static_cast<double>(n) : 0.0;
  a.description = fmt::format(
      "{} E from Weibull(shape {:.3g}, scale {:.4g} GPa), truncated at kappa {:.3g} (mass removed {:.1f} %), "
      "realised mean {:.4g} GPa",
      m.distribution == ModulusDistribution::classes ? fmt::format("{} classes of", a.class_values_Pa.size())
                                                      : std::string("continuous"),
      a.weibull_E.shape, a.weibull_E.scale / 1e9, m.truncate_kappa, 100.0 * a.truncated_mass, a.realised_mean_Pa / 1e9);
  return a;
}

stats::Weibull strength_distribution(const StrengthConfig& strength, const std::string& material_preset) {
  if (!strength.from_fit.empty()) return read_fit_distribution(strength.from_fit, "strain_energy_J", material_preset);
  return {strength.weibull_shape, strength.weibull_scale_J};
}

}  // namespace pebbledem::scenario
