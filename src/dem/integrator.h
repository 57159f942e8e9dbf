#pragma once
// Velocity Verlet for translation and rotation (as LIGGGHTS nve/sphere), split at the force
// evaluation: kick_drift before it, kick after. Free functions so that benchmarks and tests can
// call them on a store without a Simulation.
#include <vector>

#include "dem/particles.h"

namespace pebbledem::dem {

// Half kick with the current forces and torques, then a full drift of the positions. Returns the
// larger of `max_d2` and the largest squared displacement of a pebble from (x0, y0, z0), the
// positions at the last neighbour-list build.
double kick_drift(ParticleStore& store, double dt, const std::vector<double>& x0, const std::vector<double>& y0,
                  const std::vector<double>& z0, double max_d2);

// Second half kick with the new forces and torques.
void kick(ParticleStore& store, double dt);

}  // namespace pebbledem::dem
