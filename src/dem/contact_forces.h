#pragma once
// The force loops: evaluate every candidate contact (pebble-pebble and pebble-wall) with the
// Hertz-Mindlin evaluator, store per-contact results, then gather them per pebble in a fixed order.
#include <cstdint>
#include <vector>

#include "dem/contact_list.h"
#include "dem/domain.h"
#include "dem/particles.h"
#include "dem/periodic_images.h"
#include "dem/wall_forces.h"
#include "dem/walls.h"
#include "physics/hertz_mindlin.h"

namespace pebbledem::dem {

struct ForceSettings {
  double friction = 0.2;
  double damping_factor = 0.0;  // physics::damping_factor(e)
  bool limit_force = false;
  double rolling_friction = 0.0;
  double gravity_z = -9.81;  // [m/s2]
  // Non-viscous ("local") damping, as Cundall's, PFC's and Yade's NewtonIntegrator damping: each
  // component of a pebble's force and torque loses local_damping times its magnitude in the
  // direction of the pebble's velocity (its angular velocity for the torque), at the half step.
  // It drains the energy of collective, slowly decaying modes that the contacts' viscous damping
  // hardly touches, so a bed comes to rest in fewer steps; a bed at rest has no damping force, so
  // it does not change what a static equilibrium is. 0 (the default, and every loading run) is
  // off. Used for packing only ([pack] local_damping).
  double local_damping = 0.0;
};

// Per-pair terms of the current Verlet list: sqrt(m*), mixed from the two pebbles' masses once
// per list build instead of at every step (a division and a square root less per contact). E* and
// G* are mixed in the kernel from the compliances in the kinematics copy (two divisions, where
// precomputed they cost 16 B a pair to hold and to stream at every step), and R* from the radii.
// Derived data, not state: rebuilt whenever the list or the pebbles' properties change (after
// changing a pebble's E, nu, radius or density: ParticleStore::refresh_derived, then
// Simulation::invalidate_neighbors).
struct PairConstants {
  std::vector<double> sqrt_m_star;
  // The pairs of owned pebble p as `first`: [first_start[p], first_start[p + 1]) (the list is
  // sorted by first), for the ordered sums per pebble.
  std::vector<std::uint32_t> first_start;
  // Scratch of evaluate_forces, per step: the kinematics copy (KinematicsCopy) and the walls'
  // terms (dem/wall_forces.h).
  std::vector<double> kinematics, wall_terms;
  void compute(const ParticleStore& store, const PairContacts& pairs);
  std::size_t size() const { return sqrt_m_star.size(); }
};

// The kernel's copy of every pebble's (owned and ghost) kinematics, interleaved: pebble p at 12 p,
// [x y z r] [vx vy vz Ce] [wx wy wz Cs], each group 32-byte aligned, so that one 256-bit load
// brings four of a pebble's values where the store's separate arrays need four scalar loads (the
// kernel's gathers: docs/performance.md). Ce and Cs are the pebble's elastic and shear compliances
// (ParticleStore), in what were padding slots. 96 bytes a pebble, refreshed at every force
// evaluation.
struct KinematicsCopy {
  // The 64-byte aligned start of `storage`, resized for `pebbles`.
  static double* aligned(std::vector<double>& storage, std::size_t pebbles);
};

// Pebble-pebble contacts: updates history and per-pair results. The first form mixes the
// material terms on the fly; the second takes them from `constants` (computed for these pairs).
void compute_pair_forces(const ParticleStore& store, const ForceSettings& settings, double dt, PairContacts& pairs);
void compute_pair_forces(const ParticleStore& store, const ForceSettings& settings, double dt, PairContacts& pairs,
                         const PairConstants& constants);

// F and T of every owned pebble: gravity plus its contacts, summed in gather order.
void gather_forces(ParticleStore& store, const PairContacts& pairs, const WallContacts& walls,
                   const ForceSettings& settings);

// One force evaluation in one parallel region: the ghost refresh (when `refresh_offsets` is given),
// the pair and wall kernels (in static shares that match the sums'), the ordered sums per pebble
// and, when kick_dt > 0, the second half kick of velocity Verlet fused with them. The same bits as
// refresh_ghosts, compute_pair_forces, compute_wall_forces, gather_forces and kick one after the
// other, for any number of threads. No wall loads: the caller sums them exactly
// (dem/wall_load_sum.h). Returns whether every owned pebble's force and
// velocity is finite afterwards (a sum taken in the sums' loop, where the values are in cache).
// Wall time of its parts [s], as the master thread saw them: the periodic images' refresh
// (`ghosts_s`: neighbour work), the kinematics copy with the pair and wall kernels
// (`contacts_s`), the sums with the fused kick (`sums_s`).
struct ForcePhaseTimes {
  double ghosts_s = 0, contacts_s = 0, sums_s = 0;
};
// The next step's first half kick and drift, done by the sums of this evaluation (after its second
// half kick, kick_dt > 0) a block of pebbles at a time, while their values are in cache: the
// look-ahead of Simulation::step. The same bits as kick_drift at the start of the next step.
struct NextDrift {
  double dt = 0;                                       // the next step's
  const double *x0 = nullptr, *y0 = nullptr, *z0 = nullptr;  // positions at the last list build
  double max_displacement2 = 0;                        // out: the largest |x - x0|^2 after the drift
};
bool evaluate_forces(ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>* refresh_offsets,
                     const std::vector<PlaneWall>& walls, const ForceSettings& settings, double dt, PairContacts& pairs,
                     PairConstants& constants, WallContacts& wall_contacts, double kick_dt, ForcePhaseTimes& times,
                     NextDrift* next = nullptr);

// The passes of evaluate_forces on a share of the bed, for a caller that orders them itself (the
// time blocks: dem/time_blocks.h); evaluate_forces is made of them, so the same bits.
// The kernel's interleaved copy (KinematicsCopy) of store entries [begin, end), or of a list of them.
void fill_kinematics_range(const ParticleStore& store, std::size_t begin, std::size_t end, double* kin);
void fill_kinematics_entries(const ParticleStore& store, const std::uint32_t* entries, std::size_t count, double* kin);
// Pairs [begin, end) of the list from the copy `kin` (rolling torques included); the seconds'
// copies are prefetched up to pair `prefetch_limit` (0: none, for a copy in cache).
void pair_forces_range(std::size_t begin, std::size_t end, const ParticleStore& store, const double* kin,
                       const ForceSettings& settings, double dt, PairContacts& pairs, const PairConstants& constants,
                       std::size_t prefetch_limit);
// The sums of owned pebbles [p0, p1) with the second half kick of kick_dt and, with `next`, the
// next step's first half kick and drift (then returns the largest |x - x0|^2 of these pebbles;
// otherwise 0 and the forces and torques go to the store). Adds to `check` the finite-check terms.
// `out_of_cache` picks the prefetches and blocks for results that outgrew the caches. With
// `max_accel2`, raises it to the largest |F|^2 / m^2 of these pebbles (the time blocks' look-ahead).
double sum_forces_range(std::size_t p0, std::size_t p1, ParticleStore& store, const PairContacts& pairs,
                        const WallContacts& walls, const PairConstants& constants, const ForceSettings& settings,
                        double kick_dt, const NextDrift* next, bool out_of_cache, double& check, double* max_accel2 = nullptr);

}  // namespace pebbledem::dem
