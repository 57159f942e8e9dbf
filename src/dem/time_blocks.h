#pragma once
// Time blocks (temporal blocking): several steps of the bed in one sweep along it, so that a bed
// larger than the caches is read from memory once a block rather than once a step.
//
// The bed is cut across the orientation axis (dem/pair_orientation.h) into slabs at least one list
// reach thick, so every listed pair joins pebbles of one slab, or of a slab and the one above it
// (around the ring along a periodic axis): every pair points up the axis. A slab's step is two
// actions: the kernel (its pebbles' pairs as first and their wall contacts, from the positions of
// the step) and the sums (its pebbles' forces from the stored pair results, the kick and the next
// step's drift). Slabs may be at different steps at once, within the rules BlockSchedule enforces:
// a slab's kernel needs the positions of the same step of the slab above (which must not have
// drifted on), its sums need every pair it is in computed for that step: its own kernel's and the
// kernel of the slab below, done, and not yet done again for the next step. Every pair, sum and
// drift is then the very computation a plain step would do, so a block gives the bits of its steps
// taken one at a time (tests/dem/test_time_blocks.cpp), for any block length.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "dem/contact_list.h"
#include "dem/domain.h"
#include "dem/particles.h"

namespace pebbledem::dem {

struct SlabLayout {
  int axis = -1;  // -1: no layout (blocks are not possible)
  bool ring = false;  // the axis is periodic: slab 0 and the last are neighbours
  double lo = 0, width = 0;
  std::size_t count = 0;
  // Slab s holds owned pebbles [pebble_start[s], pebble_start[s + 1]) (the store sorted by slab)
  // and the periodic images ghosts[ghost_start[s] .. ghost_start[s + 1]) (store entries) of them.
  std::vector<std::uint32_t> pebble_start, ghost_start, ghosts;

  bool valid() const { return axis >= 0; }
  // The orientation axis cut into as many slabs at least `reach` thick as fit; no layout (axis
  // -1) below 3 slabs.
  static SlabLayout choose(const Domain& domain, double reach);
  // The slab of a position along the axis (clamped to the first and last).
  std::size_t slab_of(double coordinate) const;
  // After a list build on a store sorted by slab: the slabs' ranges and images, and the check
  // that every pair joins one slab or a slab (its first's) and the one above, and that the wall
  // list is grouped by pebble in store order. Leaves no layout (axis -1) if any of it fails. The
  // slab of an owned pebble is that of `listed_along`, the coordinate its pairs were listed by
  // (dem/pair_orientation.h), in which every pair points up the axis; (pebbles outside the box,
  // which a restored state may hold, count in the end slabs: a pair that then points down the
  // slabs fails the check).
  void index(const ParticleStore& store, const std::vector<double>& listed_along, const PairContacts& pairs,
             const WallContacts& walls);
};

// The slab above s of `slabs` (around the ring, or along the line: `slabs` above the last).
inline std::size_t slab_above(std::size_t s, std::size_t slabs, bool ring) {
  return s + 1 < slabs ? s + 1 : ring ? 0 : slabs;
}
// The slab below s (`slabs` below the first of a line).
inline std::size_t slab_below(std::size_t s, std::size_t slabs, bool ring) {
  return s > 0 ? s - 1 : ring ? slabs - 1 : slabs;
}

// The order of a block's actions over `slabs` slabs and `levels` steps: a wavefront that takes
// each slab one slab behind the one before it a step further (about `levels` slabs in cache at
// once), then sweeps that finish what the wavefront had to leave (around the seam of a ring).
// The wavefront goes in tiles of `tile` front positions, each taken level by level: so a level's
// actions run over `tile` neighbouring slabs in a row (one run of memory, which the prefetchers
// follow, instead of one slab's worth per jump). Every order of the tiles' levels is valid (all
// the wavefront's dependences point forward in both the front position and the level); every
// action is checked against the rules above before it is taken all the same.
class BlockSchedule {
 public:
  // 4 front positions a tile: the fastest of 1-6 on the 512,000-pebble strip (slabs of about
  // 450 KB; 1-6 % over 1), where the 8 x 8 square's 2.7 MB slabs run best in tiles of 1 (4 % over
  // 4): Simulation takes as many as fit SimulationSettings::kBlockTileBytes, at most this
  // (docs/performance-levers.md, session 21).
  static constexpr std::size_t kDefaultTile = 4;
  BlockSchedule(std::size_t slabs, bool ring, std::size_t levels, std::size_t tile = kDefaultTile);
  // kernel(s, level) and sums(s, level) for every slab and level, each once, in a valid order.
  template <class Kernel, class Sums>
  void run(Kernel&& kernel, Sums&& sums);
  // Whether the actions are allowed now (public for tests).
  bool can_kernel(std::size_t s) const;
  bool can_sum(std::size_t s) const;
  std::size_t level(std::size_t s) const { return level_[s]; }

 private:
  std::size_t slabs_, levels_, tile_;
  bool ring_;
  std::vector<std::size_t> level_;
  std::vector<bool> kernel_done_;
};

template <class Kernel, class Sums>
void BlockSchedule::run(Kernel&& kernel, Sums&& sums) {
  std::size_t remaining = 2 * slabs_ * levels_;
  const auto try_kernel = [&](std::size_t s) {
    if (!can_kernel(s)) return false;
    kernel(s, level_[s]);
    kernel_done_[s] = true, --remaining;
    return true;
  };
  const auto try_sum = [&](std::size_t s) {
    if (!can_sum(s)) return false;
    sums(s, level_[s]);
    kernel_done_[s] = false, ++level_[s], --remaining;
    return true;
  };
  // The wavefront: at front position j, step k of slab j - k, its kernel (which needs the slab
  // above at step k: the front before at step k - 1 drifted it there), then its sums (which need
  // that kernel and the one of the slab below, done at the front before); front positions in
  // tiles.
  const std::size_t fronts = slabs_ + levels_;
  for (std::size_t j0 = 0; j0 < fronts; j0 += tile_)
    for (std::size_t k = 0; k < levels_; ++k)
      for (std::size_t j = std::max(j0, k); j < std::min(fronts, j0 + tile_); ++j) {
        const std::size_t s = j - k;
        if (s < slabs_ && level_[s] == k && try_kernel(s)) try_sum(s);
      }
  // What is left: the slowest slab can always go on (its neighbours are at least as far), so
  // every sweep takes at least one action.
  while (remaining > 0) {
    bool progress = false;
    for (std::size_t s = 0; s < slabs_; ++s) {
      if (try_kernel(s)) progress = true;
      if (try_sum(s)) progress = true;
    }
    if (!progress) throw std::logic_error("BlockSchedule: no action possible");
  }
}

}  // namespace pebbledem::dem
