#include "dem/time_blocks.h"

#include <algorithm>
#include <cmath>

#include "dem/pair_orientation.h"

namespace pebbledem::dem {

SlabLayout SlabLayout::choose(const Domain& domain, double reach) {
  SlabLayout layout;
  const int axis = orientation_axis(domain);
  const double length = domain.length(axis);
  if (!(length > 0) || !(reach > 0)) return layout;
  const double slabs = std::floor(length / reach);
  // A ring of two slabs would make one slab both neighbours of the other.
  if (!(slabs >= 3)) return layout;
  layout.axis = axis;
  layout.count = static_cast<std::size_t>(slabs);
  layout.ring = domain.periodic[axis];
  layout.lo = domain.lo[axis];
  layout.width = length / slabs;
  return layout;
}

std::size_t SlabLayout::slab_of(double coordinate) const {
  const double at = std::floor((coordinate - lo) / width);
  if (!(at > 0)) return 0;  // NaN too
  return std::min(count - 1, static_cast<std::size_t>(at));
}

void SlabLayout::index(const ParticleStore& store, const std::vector<double>& listed_along, const PairContacts& pairs,
                       const WallContacts& walls) {
  const std::size_t n = store.size(), m = store.extended_size();
  std::vector<std::uint32_t> slab(m);
  for (std::size_t i = 0; i < n; ++i) slab[i] = static_cast<std::uint32_t>(slab_of(listed_along[i]));
  pebble_start.assign(count + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0 && slab[i] < slab[i - 1]) return void(*this = SlabLayout{});  // not sorted by slab
    ++pebble_start[slab[i] + 1];
  }
  for (std::size_t s = 0; s < count; ++s) pebble_start[s + 1] += pebble_start[s];
  // A ghost belongs to its owner's slab (its source's: images of images keep the owned pebble).
  ghost_start.assign(count + 1, 0);
  for (std::size_t g = n; g < m; ++g) {
    if (store.owner[g] >= n) return void(*this = SlabLayout{});  // a halo copy: not for blocks
    slab[g] = slab[store.owner[g]];
    ++ghost_start[slab[g] + 1];
  }
  for (std::size_t s = 0; s < count; ++s) ghost_start[s + 1] += ghost_start[s];
  ghosts.resize(m - n);
  std::vector<std::uint32_t> fill(ghost_start.begin(), ghost_start.end() - 1);
  for (std::size_t g = n; g < m; ++g) ghosts[fill[slab[g]]++] = static_cast<std::uint32_t>(g);
  // Every pair within a slab or from it to the slab above (its pebbles listed in order along the
  // axis: dem/pair_orientation.h).
  const auto in_reach = [&](std::uint32_t first, std::uint32_t second) {
    return second == first || second == slab_above(first, count, ring);
  };
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (pairs.first[k] >= n || !in_reach(slab[pairs.first[k]], slab[pairs.second[k]])) return void(*this = SlabLayout{});
  // The kernel of a slab takes its pebbles' wall contacts as one run of the list (and the runs
  // are the whole list).
  if (walls.gather_start.size() != n + 1 || walls.gather_start[n] != walls.size()) return void(*this = SlabLayout{});
  for (std::size_t p = 0; p < n; ++p)
    for (std::uint32_t e = walls.gather_start[p]; e < walls.gather_start[p + 1]; ++e)
      if (walls.gather_index[e] != e || walls.pebble[e] != p) return void(*this = SlabLayout{});
}

BlockSchedule::BlockSchedule(std::size_t slabs, bool ring, std::size_t levels, std::size_t tile)
    : slabs_(slabs), levels_(levels), tile_(std::max<std::size_t>(tile, 1)), ring_(ring), level_(slabs, 0),
      kernel_done_(slabs, false) {}

bool BlockSchedule::can_kernel(std::size_t s) const {
  if (kernel_done_[s] || level_[s] >= levels_) return false;
  // Its pairs read the positions of this step of the slab above: it must not have drifted on.
  const std::size_t above = slab_above(s, slabs_, ring_);
  return above == slabs_ || level_[above] == level_[s];
}

bool BlockSchedule::can_sum(std::size_t s) const {
  if (!kernel_done_[s]) return false;
  // Its pairs with the slab below computed for this step (that slab's kernel of the next step
  // cannot come before this sum: it waits for this slab to drift on).
  const std::size_t below = slab_below(s, slabs_, ring_);
  return below == slabs_ || level_[below] + (kernel_done_[below] ? 1 : 0) > level_[s];
}

}  // namespace pebbledem::dem
