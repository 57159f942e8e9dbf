#include "dem/time_blocks.h"

#include <algorithm>
#include <cmath>

namespace pebbledem::dem {

SlabLayout SlabLayout::choose(const Domain& domain, double reach) {
  SlabLayout layout;
  std::size_t best = 0;
  for (int a = 0; a < 3; ++a) {
    const double length = domain.length(a);
    if (!(length > 0) || !(reach > 0)) continue;
    const auto slabs = static_cast<std::size_t>(std::floor(length / reach));
    if (slabs > best) best = slabs, layout.axis = a;
  }
  // A ring of two slabs would make one slab both neighbours of the other.
  if (best < 3) return SlabLayout{};
  layout.count = best;
  layout.ring = domain.periodic[layout.axis];
  layout.lo = domain.lo[layout.axis];
  layout.width = domain.length(layout.axis) / static_cast<double>(best);
  return layout;
}

std::size_t SlabLayout::slab_of(double coordinate) const {
  const double at = std::floor((coordinate - lo) / width);
  if (!(at > 0)) return 0;  // NaN too
  return std::min(count - 1, static_cast<std::size_t>(at));
}

void SlabLayout::index(const ParticleStore& store, const PairContacts& pairs, const WallContacts& walls) {
  const std::vector<double>& c = axis == 0 ? store.x : axis == 1 ? store.y : store.z;
  const std::size_t n = store.size(), m = store.extended_size();
  std::vector<std::uint32_t> slab(m);
  for (std::size_t i = 0; i < n; ++i) slab[i] = static_cast<std::uint32_t>(slab_of(c[i]));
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
  const auto neighbours = [&](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t d = a > b ? a - b : b - a;
    return d <= 1 || (ring && d == count - 1);
  };
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (pairs.first[k] >= n || !neighbours(slab[pairs.first[k]], slab[pairs.second[k]])) return void(*this = SlabLayout{});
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
  bool ok = true;
  // Its pairs read the neighbours' positions of this step: none may have drifted on.
  for_neighbours(s, [&](std::size_t b) { ok = ok && level_[b] == level_[s]; });
  return ok;
}

bool BlockSchedule::can_sum(std::size_t s) const {
  if (!kernel_done_[s]) return false;
  bool ok = true;
  // Every pair it shares computed for this step, and not yet for the next.
  for_neighbours(s, [&](std::size_t b) {
    ok = ok && ((level_[b] == level_[s] && kernel_done_[b]) || (level_[b] == level_[s] + 1 && !kernel_done_[b]));
  });
  return ok;
}

}  // namespace pebbledem::dem
