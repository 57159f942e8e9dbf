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

// Where pebbles' forces [N] and torques [N m] are: the store's arrays, or a block of them.
struct PebbleLoads {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  static PebbleLoads of(ParticleStore& s) { return {s.fx.data(), s.fy.data(), s.fz.data(), s.tx.data(), s.ty.data(), s.tz.data()}; }
};

// Pebbles [begin, end): the second half kick of this step (kick_half_dt each way, as kick does),
// then the next step's first half kick and drift (as kick_drift with dt), the same expressions in
// the same order, so the same bits as the two passes one after the other. Pebble p's force and
// torque are read from `loads` at p - begin (a block of the sums'), not from the store. Returns the
// larger of `max_d2` and the largest squared displacement from (x0, y0, z0); adds to `check` a sum
// that is finite only if every force and every velocity after this step's kick is (the check
// evaluate_forces takes). For the look-ahead of Simulation::step, right after a block's sums.
double kick_then_kick_drift(std::size_t begin, std::size_t end, ParticleStore& store, const PebbleLoads& loads,
                            double kick_half_dt, double dt, const double* x0, const double* y0, const double* z0, double max_d2,
                            double& check);

}  // namespace pebbledem::dem
