#include "dem/timestep.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace pebbledem::dem {

double rayleigh_timestep(double radius, double density, double E, double nu) {
  const double G = E / (2.0 * (1.0 + nu));
  return std::numbers::pi * radius * std::sqrt(density / G) / (0.1631 * nu + 0.8766);
}

double hertz_contact_duration(double m_star, double R_star, double E_star, double impact_speed) {
  // t_c = 2.94 delta_max / v with delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5): R* enters to
  // the first power (the earlier R*^2 had the wrong units and overestimated t_c by R*^(-1/5),
  // about 6x for 0.25 mm pebbles; checked against Chung & Ooi test 1-3 values in
  // tests/validation/test_timestep_estimate.cpp).
  return 2.868 * std::pow(m_star * m_star / (R_star * E_star * E_star * impact_speed), 0.2);
}

void TimestepEstimate::choose() {
  // LIGGGHTS' own limits at the default safety factor 0.2: 20 % of Rayleigh, 10 % of Hertz.
  chosen_s = std::min(safety_factor * rayleigh_s, 0.5 * safety_factor * hertz_s);
}

std::string TimestepEstimate::describe() const {
  return fmt::format("time step {:.3g} s = min({:.2f} x Rayleigh {:.3g} s, {:.2f} x Hertz contact time {:.3g} s at 1 m/s)",
                     chosen_s, safety_factor, rayleigh_s, 0.5 * safety_factor, hertz_s);
}

TimestepEstimate estimate_timestep(const ParticleStore& s, const std::vector<PlaneWall>& walls, double safety_factor,
                                   double impact_speed) {
  TimestepEstimate e;
  e.rayleigh_s = INFINITY;
  e.hertz_s = INFINITY;
  double wall_compliance = INFINITY;
  for (const auto& w : walls) wall_compliance = std::min(wall_compliance, w.elastic_compliance());
  for (std::size_t i = 0; i < s.size(); ++i) {
    e.rayleigh_s = std::min(e.rayleigh_s, rayleigh_timestep(s.radius[i], s.density[i], s.youngs_modulus[i], s.poisson_ratio[i]));
    // Two identical pebbles, and the pebble against the stiffest wall.
    const double pair = hertz_contact_duration(0.5 * s.mass[i], 0.5 * s.radius[i], 0.5 / s.elastic_compliance[i], impact_speed);
    e.hertz_s = std::min(e.hertz_s, pair);
    if (std::isfinite(wall_compliance))
      e.hertz_s = std::min(e.hertz_s, hertz_contact_duration(s.mass[i], s.radius[i],
                                                             1.0 / (s.elastic_compliance[i] + wall_compliance), impact_speed));
  }
  e.safety_factor = safety_factor;
  e.choose();
  return e;
}

}  // namespace pebbledem::dem
