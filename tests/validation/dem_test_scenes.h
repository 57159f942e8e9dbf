#pragma once
// Small scenes for the validation tests: a helper that builds a Simulation from a few pebbles,
// and runs it until a condition, so each test states only its physics.
#include <functional>
#include <vector>

#include "dem/simulation.h"
#include "physics/damping.h"

namespace pebbledem::scenes {

struct SceneOptions {
  double friction = 0.0;
  double restitution = 1.0;
  double gravity_z = 0.0;
  double timestep_s = 1e-8;
  double skin_m = 1e-4;
  double rolling_friction = 0.0;
};

inline dem::Simulation make_scene(dem::ParticleStore particles, std::vector<dem::PlaneWall> walls,
                                  const SceneOptions& o, dem::Domain domain = {}) {
  dem::SimulationSettings settings;
  settings.forces.friction = o.friction;
  settings.forces.damping_factor = physics::damping_factor(o.restitution);
  settings.forces.gravity_z = o.gravity_z;
  settings.forces.rolling_friction = o.rolling_friction;
  settings.timestep_s = o.timestep_s;
  settings.skin_m = o.skin_m;
  if (domain.hi == domain.lo) domain.lo = {-1, -1, -1}, domain.hi = {1, 1, 1};
  return dem::Simulation(std::move(particles), domain, std::move(walls), settings);
}

}  // namespace pebbledem::scenes
