#pragma once
// Measurements of a bed between walls at one instant: wall stresses, the Love-Weber stress tensor
// from the contacts, packing fraction, coordination number, contact-force statistics, kinetic
// energy. Also the list of touching contacts (for contacts_at_peak.csv and crush prediction).
// Sums are exact (common/exact_sum.h) and, in a run split between MPI ranks, taken over all ranks
// (each pair counted once), so a measurement has the same bits on any number of ranks.
#include <array>
#include <string>
#include <vector>

#include "dem/simulation.h"

namespace pebbledem::analysis {

// Which walls play which role in an oedometer (indices into Simulation::walls(), -1 if absent).
struct OedometerFrame {
  int bottom = -1;
  int platen = -1;
  std::vector<int> side_walls;
  double area_m2 = 0;  // horizontal cross-section
  double side_area_m2(double height) const;  // total side wall area at a bed height
  double side_length_m = 0;  // perimeter of side walls (length along y of each x wall, summed)
};

struct BedSample {
  double time_s = 0;
  double platen_position_m = 0;  // z of the platen
  double platen_stress_Pa = 0;
  double bottom_stress_Pa = 0;
  double side_wall_stress_Pa = 0;  // mean normal stress on the side walls
  double side_wall_shear_Pa = 0;   // mean vertical shear (friction) on the side walls
  std::array<double, 6> stress_Pa{};  // Love-Weber, compression positive: xx yy zz xy xz yz
  double packing_fraction = 0;     // pebble volume / volume between bottom and platen
  double coordination_number = 0;  // 2 x pebble-pebble contacts / pebbles
  double mean_contact_force_N = 0;  // pebble-pebble normal forces of touching contacts
  double max_contact_force_N = 0;
  double kinetic_energy_J = 0;      // translation + rotation
  std::size_t contacts = 0;
};

// Collective in a decomposed run: every rank calls it and gets the whole bed's values.
BedSample sample_bed(const dem::Simulation& sim, const OedometerFrame& frame);

// Of the pebbles in the store (one rank's in a decomposed run), summed exactly [J].
double kinetic_energy(const dem::ParticleStore& particles);
// Of the whole bed (collective in a decomposed run) [J].
double kinetic_energy(const dem::Simulation& sim);

// Whether this rank counts pair (first, second) of its list in bed-wide statistics: pairs across a
// sub-domain face are in both ranks' lists; the rank of the lower-id pebble counts them. Always
// true in a serial run.
inline bool pair_counted_here(const dem::ParticleStore& s, std::size_t first, std::size_t second) {
  return s.is_local(s.pebble_id(first) < s.pebble_id(second) ? first : second);
}

// 56 B a contact: the wall by its index in the simulation's walls, not its name (a string was
// 32 B of 88, at the largest moment of a run's memory: docs/performance.md, "A run's memory,
// session 26"); wall_names gives the names.
struct ContactRecord {
  std::uint32_t i = 0;        // pebble id
  std::uint32_t wall = 0;     // for wall contacts, the wall's index in Simulation::walls()
  std::int64_t j = -1;        // other pebble id, or -1 for a wall
  double normal_force_N = 0;
  double tangential_force_N = 0;
  double overlap_m = 0;
  double E_star_Pa = 0;
  double R_star_m = 0;
};

// Every touching contact (normal force > 0) this rank counts (all of them in a serial run):
// pebble-pebble with i < j, sorted by (i, j), then pebble-wall sorted by (i, wall index), so the list
// does not depend on the order of pebbles in memory or of the contacts in the lists.
std::vector<ContactRecord> touching_contacts(const dem::Simulation& sim);
// Its records whose smaller pebble id lies in [id_begin, id_end), of the pairs or (`walls`) of the
// wall contacts: over a partition of the ids, the pairs' parts then the walls', in order, are
// touching_contacts (a file written a part at a time holds a part of the records at once).
std::vector<ContactRecord> touching_contacts(const dem::Simulation& sim, std::uint32_t id_begin, std::uint32_t id_end, bool walls);
// Every touching contact of the pebbles this rank owns, a pair across two ranks on both: what a
// check of those pebbles (crushing) needs. Serially the records of touching_contacts.
std::vector<ContactRecord> contacts_of_owned_pebbles(const dem::Simulation& sim);
// Sorts records as touching_contacts does (after gathering those of several ranks).
void sort_contact_records(std::vector<ContactRecord>& records);
// The names of the walls that records index (ContactRecord::wall).
std::vector<std::string> wall_names(const dem::Simulation& sim);

}  // namespace pebbledem::analysis
