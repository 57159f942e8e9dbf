#pragma once
// Candidate contacts from the Verlet list, with their history and last forces, in flat arrays.
// Pebble-pebble pairs form a half list: each physical pair once, `first` the lower pebble along
// the orientation axis (dem/pair_orientation.h; owned, or a halo copy of another rank's pebble:
// those pairs come last), `second` the other or its periodic image. Forces are computed per pair,
// stored, then summed per pebble in a fixed order (its `gather` list of pairs it is second of,
// then its run of pairs as first, both by partner id: dem/gather_table.h): parallel, no atomics,
// and the same result for any number of threads, any memory order and any split between MPI
// ranks.
// The stored forces also feed statistics and crushing.
#include <cstdint>
#include <vector>

namespace pebbledem::dem {

struct PairContacts {
  std::vector<std::uint32_t> first, second;  // store entries (first: owned but for halo-first pairs)
  std::vector<double> shear_x, shear_y, shear_z;  // tangential spring xi [m], 0 when not touching
  // Results of the last force evaluation, on `first` (the opposite acts on second's owner):
  std::vector<double> force_x, force_y, force_z;  // total contact force [N]
  // (No normal force: pair_normal_force, dem/pair_normal_force.h, takes it from F and the positions.)
  std::vector<double> overlap;                    // delta [m], 0 when not touching
  // n x F_t: the torque on a pebble is -(r - delta/2) (n x F_t), lever arm to the middle of the
  // overlap as LIGGGHTS' cri/crj (surface_model_default.h), so that both pebbles' tangential
  // forces act at one point and the pair conserves angular momentum.
  std::vector<double> arm_x, arm_y, arm_z;
  std::vector<double> roll_x, roll_y, roll_z;     // rolling torque on first (empty when disabled)

  // Per owned pebble p, the pairs whose `second` it owns, in increasing id of their first:
  // gather_index[gather_start[p] .. gather_start[p + 1]). (The pairs it is `first` of are one
  // contiguous run of the list, which is sorted by first and, within a run, by the id of second:
  // PairConstants::first_start.)
  std::vector<std::uint32_t> gather_start, gather_index;

  std::size_t size() const { return first.size(); }
  void resize(std::size_t n, bool rolling);
};

struct WallContacts {
  std::vector<std::uint32_t> pebble, wall;
  std::vector<double> shear_x, shear_y, shear_z;
  std::vector<double> force_x, force_y, force_z;  // on the pebble [N]
  std::vector<double> normal_force;  // signed normal part [N], 0 when not touching (the wall loads' sums)
  std::vector<double> overlap;  // delta [m]; lever arm r - delta/2 as for pairs (LIGGGHTS' cr)
  std::vector<double> arm_x, arm_y, arm_z;
  std::vector<double> roll_x, roll_y, roll_z;
  std::vector<std::uint32_t> gather_start, gather_index;  // per pebble, entry = contact index

  std::size_t size() const { return pebble.size(); }
  void resize(std::size_t n, bool rolling);
};

}  // namespace pebbledem::dem
