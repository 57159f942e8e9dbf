#pragma once
// Cell list plus Verlet list with skin. The build is linear in the number of pebbles: pebbles are
// binned into cells of at least the largest cutoff, and each owned pebble scans the 27 cells
// around it. Contact history is carried across rebuilds by matching the pebbles' stable ids.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/contact_list.h"
#include "dem/domain.h"
#include "dem/particles.h"
#include "dem/periodic_images.h"
#include "dem/walls.h"

namespace pebbledem::dem {

// Tangential history of touching contacts, keyed by stable ids, taken before a rebuild.
struct HistorySnapshot {
  // Pair entries grouped by the first id through a CSR over ids.
  std::vector<std::uint32_t> pair_start;  // size n_ids + 1
  std::vector<std::uint32_t> pair_other;
  std::vector<double> pair_sx, pair_sy, pair_sz;
  // Wall entries, same grouping.
  std::vector<std::uint32_t> wall_start;
  std::vector<std::uint32_t> wall_index;
  std::vector<double> wall_sx, wall_sy, wall_sz;
};

HistorySnapshot take_history_snapshot(const ParticleStore& store, const PairContacts& pairs,
                                      const WallContacts& wall_contacts);
// The same into `into`, in the capacity its arrays already hold (the guards' last good state,
// saved every 200 steps: Simulation::save_list_free_state).
void take_history_snapshot(const ParticleStore& store, const PairContacts& pairs, const WallContacts& wall_contacts,
                           HistorySnapshot& into);

// Per store entry its coordinate now along the orientation axis of `domain`, an image's that of
// its pebble: the `listed_along` of a fresh build (for tests and benchmarks).
std::vector<double> listed_along_now(const ParticleStore& store, const Domain& domain);

class NeighborSearch {
 public:
  // Rebuilds both candidate lists for the current positions (ghosts included) with Verlet skin
  // `skin`, then restores the tangential history of contacts present in `history`. `domain` gives
  // the periodic lengths (the grid folds an empty gap along a periodic axis, bin()) and the axis
  // the pairs point up (dem/pair_orientation.h); `image_offsets` the ghosts' periodic offsets
  // (one per ghost, as append_periodic_ghosts makes them; zero for halo copies); `listed_along`
  // per store entry the coordinate along that axis the pairs are listed by (an image's: its
  // pebble's; listed_along_now gives the positions').
  void build(const ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>& image_offsets,
             const std::vector<double>& listed_along, const std::vector<PlaneWall>& walls, double skin, bool rolling,
             const HistorySnapshot& history, PairContacts& pairs, WallContacts& wall_contacts);
  // Cells per axis of the last build's grid (for tests and diagnostics).
  std::array<int, 3> grid_cells() const { return {cells_[0], cells_[1], cells_[2]}; }
  // Bytes held by the cell grid and the per-thread scratch lists (capacity).
  std::size_t memory_bytes() const;

 private:
  void bin(const ParticleStore& store, const Domain& domain, double cell_size);
  void build_pairs(const ParticleStore& store, double skin, PairContacts& pairs);
  void append_halo_first_pairs(const ParticleStore& store, double skin, PairContacts& pairs);
  void build_wall_contacts(const ParticleStore& store, const std::vector<PlaneWall>& walls, double skin,
                           WallContacts& wall_contacts);

  // Cell grid over the bounding box of owned and ghost pebbles (folded: bin()).
  double origin_[3] = {0, 0, 0};
  double inverse_cell_ = 1.0;
  bool rolling_ = false;
  int cells_[3] = {1, 1, 1};
  // Per axis: entries at or above fold_at_ are binned one period_ lower (+inf: no fold).
  double fold_at_[3] = {INFINITY, INFINITY, INFINITY};
  double period_[3] = {0, 0, 0};
  double folded(int axis, double c) const { return c >= fold_at_[axis] ? c - period_[axis] : c; }
  std::vector<std::uint32_t> cell_start_, cell_items_, cell_of_;
  // During a build (dem/pair_orientation.h): per store entry the coordinate the pairs are listed
  // by; per ghost its periods along the orientation axis (every third byte of the image offsets).
  const double* listed_along_ = nullptr;
  const std::int8_t* image_offset_along_ = nullptr;
  // How many periods along the orientation axis entry e is an image (0: owned, a halo copy).
  int image_along(std::size_t e, std::size_t owned) const { return e < owned ? 0 : image_offset_along_[3 * (e - owned)]; }
  std::vector<std::vector<std::uint32_t>> thread_first_, thread_second_;
  std::size_t last_total_ = 0;  // pairs in the last list
};

}  // namespace pebbledem::dem
