#pragma once
// The benchmarks' stand-in bed: a periodic FCC crystal of the paper's pebbles (R = 0.25 mm,
// E = 90 GPa), 4 cells^3 pebbles with nearest neighbours at 2R and a 1 um jitter, so that about
// half of the Verlet candidates touch, as in the settled bed; small random velocities and spins.
#include <cmath>
#include <utility>

#include "dem/simulation.h"
#include "physics/damping.h"
#include "stats/random_stream.h"

namespace pebbledem::bench {

inline dem::Simulation make_fcc_crystal(int cells) {
  constexpr double R = 0.25e-3;
  const double a = 2.0 * R * std::sqrt(2.0);  // FCC cube edge for nearest neighbours at 2R
  stats::RandomStream rng(7);
  dem::ParticleStore p;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int k = 0; k < cells; ++k)
    for (int j = 0; j < cells; ++j)
      for (int i = 0; i < cells; ++i)
        for (const auto& b : basis) {
          const double jitter = 1e-6;
          const std::size_t n = p.add({(i + b[0] + 0.25) * a + rng.uniform(-jitter, jitter), (j + b[1] + 0.25) * a + rng.uniform(-jitter, jitter),
                                       (k + b[2] + 0.25) * a + rng.uniform(-jitter, jitter)},
                                      R, 2400, 90e9, 0.24);
          p.vx[n] = rng.uniform(-1e-3, 1e-3), p.vy[n] = rng.uniform(-1e-3, 1e-3), p.vz[n] = rng.uniform(-1e-3, 1e-3);
          p.wx[n] = rng.uniform(-1, 1), p.wy[n] = rng.uniform(-1, 1), p.wz[n] = rng.uniform(-1, 1);
        }
  dem::Domain domain;
  domain.lo = {0, 0, 0}, domain.hi = {cells * a, cells * a, cells * a}, domain.periodic = {true, true, true};
  dem::SimulationSettings settings;
  settings.forces.friction = 0.2;
  settings.forces.damping_factor = physics::damping_factor(0.1);
  settings.forces.gravity_z = 0.0;
  settings.timestep_s = 4.41e-8;
  settings.skin_m = 0.2 * R;
  return dem::Simulation(std::move(p), domain, {}, settings);
}

}  // namespace pebbledem::bench
