#pragma once
// Particle state as a structure of arrays. Every pebble carries its own radius, density, Young's
// modulus, Poisson ratio and crush strain energy, so pair properties are mixed per contact and a
// modulus per pebble costs the same as one modulus for all (no table of types).
//
// The arrays hold `size()` owned pebbles first, then ghosts up to `extended_size()`: halo copies of
// pebbles owned by other ranks of a decomposed run (src/parallel/), then periodic images of owned
// pebbles and of halo copies. A ghost's `owner` is the entry it is copied from; a halo copy is its
// own source (refreshed by the halo exchange), an image is refreshed from its source every step.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pebbledem::dem {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

struct ParticleStore {
  // --- per pebble, owned and ghosts ---
  std::vector<double> x, y, z;     // position [m]
  std::vector<double> vx, vy, vz;  // velocity [m/s]
  std::vector<double> wx, wy, wz;  // angular velocity [rad/s]
  std::vector<double> radius;      // [m]
  // Material mixing terms, precomputed per pebble so that a contact needs two adds and a divide:
  // 1/E* = elastic_compliance_i + elastic_compliance_j, with (1 - nu^2)/E;
  // 1/G* = shear_compliance_i + shear_compliance_j, with 2 (2 - nu)(1 + nu)/E.
  std::vector<double> elastic_compliance;  // [1/Pa]
  std::vector<double> shear_compliance;    // [1/Pa]
  std::vector<double> mass;                // [kg]
  // Per entry: the entry this one images: itself for an owned pebble and for a halo copy (index >=
  // size()), the owned pebble or halo copy for a periodic image. owner < size() means local.
  std::vector<std::uint32_t> owner;
  std::vector<std::uint32_t> ghost_id;  // per ghost (entry size() + k): the stable id of its pebble

  // --- per owned pebble only ---
  std::vector<std::uint32_t> id;  // stable id (input order), survives re-sorting
  std::vector<double> fx, fy, fz;  // force [N]
  std::vector<double> tx, ty, tz;  // torque [N m]
  std::vector<double> density;         // [kg/m3]
  std::vector<double> youngs_modulus;  // [Pa]
  std::vector<double> poisson_ratio;
  std::vector<double> crush_energy;    // lab strain energy at crush W [J] (0 if not assigned)
  // (The inverse mass and moment of inertia are not stored: inverse_mass, inverse_inertia.)

  std::size_t size() const { return id.size(); }
  std::size_t extended_size() const { return x.size(); }
  // The stable id of the pebble entry e (owned or ghost) stands for.
  std::uint32_t pebble_id(std::size_t e) const { return e < size() ? id[e] : ghost_id[e - size()]; }
  // True when entry e is an owned pebble or a periodic image of one (not a copy from another rank).
  bool is_local(std::size_t e) const { return owner[e] < size(); }

  // Appends an owned pebble (before any ghosts exist) and derives mass, inertia and compliances.
  std::size_t add(const Vec3& position, double radius_m, double density_kg_m3, double E_Pa, double nu,
                  double crush_energy_J = 0.0);
  // Recomputes the derived per-pebble terms of pebble i after its E, nu, radius or density changed.
  void refresh_derived(std::size_t i);
  // Drops all ghosts (extended arrays shrink back to size()).
  void clear_ghosts();
  // Becomes a copy of `from`'s owned pebbles, without its ghosts, in the capacity these arrays
  // already hold (a state kept in memory and saved again and again: Simulation::save_list_free_state).
  // With OwnedArrays::motion only what changes from step to step is copied (positions,
  // velocities, spins, forces, torques, and the ids): the constants (radius, mass, materials,
  // crush energy, the derived terms and `owner`) are left empty, their memory given back, until
  // complete_constants. The guards' last good state is kept so: 84 B a pebble less.
  enum class OwnedArrays { all, motion };
  void assign_owned(const ParticleStore& from, OwnedArrays arrays = OwnedArrays::all);
  // False after assign_owned(from, OwnedArrays::motion) until complete_constants.
  bool has_constants() const;
  // Takes each pebble's constants from the owned pebble of the same id in `from`, in whatever
  // order `from` holds them: `from` is a later state of the same bed, whose constants have not
  // changed since (the caller completes first where they are about to change: crushing). Throws
  // std::invalid_argument if an id is not owned by `from`.
  void complete_constants(const ParticleStore& from);
  // Appends a ghost image of entry `of` (owned pebble or halo copy) shifted by `shift`.
  void add_ghost(std::size_t of, const Vec3& shift);
  // Appends a halo copy of a pebble owned by another rank (its own source; mass > 0, radius > 0).
  void add_halo(std::uint32_t pebble, const Vec3& position, const Vec3& velocity, const Vec3& spin, double radius_m,
                double elastic_compliance_1_Pa, double shear_compliance_1_Pa, double mass_kg);
  // Fills ghost_id from owner for ghosts that are all periodic images of owned pebbles (a state
  // saved before ghost ids existed, or read from a checkpoint that does not store them).
  void derive_ghost_ids();
  // Reorders owned pebbles by `order` (new position k holds old order[k]; a subset drops the rest);
  // requires no ghosts.
  void permute(const std::vector<std::uint32_t>& order);
  void reserve(std::size_t n);
};

// A pebble's 1/m [1/kg] and 1/I [1/(kg m2)] (a solid sphere: I = 2/5 m r^2), from its mass and
// radius where the integrator needs them: two divisions a pebble a step, where stored they took
// 16 B a pebble to hold and to stream. Every user calls these, so every user gets the same bits.
inline double inverse_mass(double mass_kg) { return 1.0 / mass_kg; }
inline double inverse_inertia(double mass_kg, double radius_m) { return 1.0 / (0.4 * mass_kg * radius_m * radius_m); }

// Reorders one per-pebble array as ParticleStore::permute does the store's (new position k holds
// old order[k]), for arrays kept beside the store (a rebuild's reference positions).
void permute_values(std::vector<double>& values, const std::vector<std::uint32_t>& order);

}  // namespace pebbledem::dem
