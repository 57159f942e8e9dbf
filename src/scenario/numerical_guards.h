#pragma once
// Numerical guards of a running simulation: checks that cost a scan of the pebbles and contacts,
// run every few dozen steps, that stop a run going wrong before it writes nonsense: non-finite
// positions, velocities or forces; an overlap above a fraction of the radius; a pebble through an
// active wall or far outside the box; kinetic energy above what the walls, gravity and the start
// put in (an explicit integrator with too large a step creates energy). The message names the
// step, the pebbles (by id) and the likely cause.
#include <string>

#include <limits>

#include "dem/simulation.h"

namespace pebbledem::scenario {

struct GuardLimits {
  double max_overlap_fraction = 0.1;   // of the smaller radius of the contact
  double energy_factor = 2.0;          // kinetic energy / energy put in
  // Softened (crushed) pebbles overlap freely: those whose elastic compliance (1 - nu^2)/E is at
  // least this [1/Pa]. A compliance, not a modulus, because the halo copies of another rank's
  // pebbles carry their compliance only: a split run must exempt the pairs the serial run does.
  double exempt_above_compliance_1_Pa = std::numeric_limits<double>::infinity();
  double platen_speed_m_s = 0.0;       // for the likely cause
};

// The energy that can become kinetic: the kinetic energy now plus the potential energy of every
// pebble above the lowest point of the box [J].
double available_energy(const dem::Simulation& sim);

// Empty when the state passes, else a one-line message "step N: what (pebbles ...); likely cause".
// energy_in_J: available_energy at the start plus the work of the moving walls since.
std::string check_numerics(const dem::Simulation& sim, const GuardLimits& limits, double energy_in_J);

// A cheap test run every step: the sum of every force and velocity component is finite. A state
// that blows up goes non-finite in its forces first, one step before its positions would (and a
// neighbour search on non-finite positions cannot bin them).
bool forces_and_velocities_finite(const dem::Simulation& sim);

// The likely cause of a state going wrong, from the time step against the stiffest contact's
// estimates and the platen speed against the impact overlap it produces.
std::string likely_cause(const dem::Simulation& sim, const GuardLimits& limits);

}  // namespace pebbledem::scenario
