#pragma once
// Stability of the time step for the contact network as it is now, not for one impact.
//
// Why: the a-priori estimates (dem/timestep.h: 20 % of Rayleigh, 10 % of Hertz at 1 m/s) look at
// one contact. Under load a pebble has many stiff contacts at once, and with the heavy damping of
// the paper's beds (restitution 0.1: the tangential contact mode is critically damped) the
// explicit damping of velocity Verlet goes unstable first: in the paper's bed A.1 at the default
// step the rotational modes of the most loaded pebbles blew up above about 4.7 MPa (kinetic
// energy x 200, strain at 6 MPa 0.875 % instead of 0.712 %; docs/physics.md). Yade's
// GlobalStiffnessTimeStepper answers the same problem by recomputing the step from the current
// contact stiffnesses; we do it with the contacts' own linearised operators.
//
// The linearised equations of motion about the current state are M a = -K u - C v over the six
// degrees of freedom of every owned pebble (three translations, three rotations; ghosts are their
// owner's degrees of freedom), with per contact the tangent stiffnesses S_n = 2 E* a and
// S_t = 8 G* a (a = sqrt(R* delta)) and the damping coefficients of the LIGGGHTS form,
// gamma = damping_factor sqrt(m*) sqrt(S), acting on the relative velocity of the contact points
// (lever arms r - delta/2, as the force kernel). Power iteration on M^-1/2 K M^-1/2 and on
// M^-1/2 C M^-1/2 gives the largest angular frequency omega and damping rate c. Velocity Verlet
// with the half-step velocity in the damping force is the leapfrog scheme, whose amplification
// matrix for x'' = -omega^2 x - c x' is stable when omega^2 dt^2 + 2 c dt < 4.
#include <cstddef>
#include <memory>
#include <vector>

#include "dem/contact_forces.h"
#include "dem/contact_list.h"
#include "dem/particles.h"
#include "dem/subdomain_exchange.h"
#include "dem/walls.h"

namespace pebbledem::dem {

struct NetworkStability {
  double max_angular_frequency_rad_s = 0;  // omega of the stiffest linearised mode
  double max_damping_rate_1_s = 0;         // c of the most damped mode
  double critical_timestep_s = 0;          // largest stable step for both together (infinite without contacts)
  std::size_t touching_contacts = 0;
};

// The largest dt with omega^2 dt^2 + 2 c dt < 4 (leapfrog with explicit damping).
double leapfrog_critical_timestep(double angular_frequency_rad_s, double damping_rate_1_s);

class NetworkStabilityWorkspace;

// Power iteration over the touching pair and wall contacts of the last force evaluation (their
// overlaps) at the current positions. Each pebble sums its contacts in the gather tables' order
// (partners by id) and the dot products are exact sums, so the result does not depend on the
// thread count, the memory order or, with `exchange` (a run split between MPI ranks: collective,
// one halo exchange of the iterate per iteration), the number of ranks: the time step it sets has
// the same bits everywhere. Costs about 2 x `iterations` passes over the contacts.
NetworkStability estimate_network_stability(const ParticleStore& store, const PairContacts& pairs,
                                            const WallContacts& wall_contacts, const std::vector<PlaneWall>& walls,
                                            const ForceSettings& settings, int iterations = 25,
                                            SubdomainExchange* exchange = nullptr, NetworkStabilityWorkspace* workspace = nullptr);

// The buffers of estimate_network_stability, kept between checks: a compression run checks every
// 1,000 steps, and fresh buffers each time (about 7 MB for the 8,000-pebble bed) cost a fifth of a
// check in page faults and zeroing.
class NetworkStabilityWorkspace {
 public:
  NetworkStabilityWorkspace();
  ~NetworkStabilityWorkspace();
  NetworkStabilityWorkspace(NetworkStabilityWorkspace&&) noexcept;
  NetworkStabilityWorkspace& operator=(NetworkStabilityWorkspace&&) noexcept;
  std::size_t bytes() const;  // what the buffers hold now (capacities)
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  friend NetworkStability estimate_network_stability(const ParticleStore&, const PairContacts&, const WallContacts&,
                                                     const std::vector<PlaneWall>&, const ForceSettings&, int, SubdomainExchange*,
                                                     NetworkStabilityWorkspace*);
};

}  // namespace pebbledem::dem
