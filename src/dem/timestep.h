#pragma once
// Critical time step estimates for the stiffest contact (docs/physics.md):
//   Rayleigh: dt_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu));
//   Hertz:    the duration of an elastic impact at relative speed v,
//             t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
// The engine uses min(safety dt_R, safety/2 t_c) unless the user fixes the step: at the default
// safety factor 0.2 these are LIGGGHTS' warning limits (20 % of Rayleigh, 10 % of Hertz).
#include <string>

#include "dem/particles.h"
#include "dem/walls.h"

namespace pebbledem::dem {

double rayleigh_timestep(double radius, double density, double E, double nu);
double hertz_contact_duration(double m_star, double R_star, double E_star, double impact_speed);

struct TimestepEstimate {
  double rayleigh_s = 0;
  double hertz_s = 0;  // Hertz contact duration of the stiffest contact at impact_speed
  double safety_factor = 0;
  double chosen_s = 0;
  // chosen_s from the limits above (again after they were reduced over the ranks of a split start).
  void choose();
  std::string describe() const;
};

// Scans every pebble (and its contact with the stiffest wall) for the smallest estimates.
TimestepEstimate estimate_timestep(const ParticleStore& store, const std::vector<PlaneWall>& walls,
                                   double safety_factor, double impact_speed);

}  // namespace pebbledem::dem
