#pragma once
// The split of the box into one sub-domain per rank: a grid of sub-domains along the box's
// non-periodic axes (a periodic axis stays whole in every sub-domain, so periodic images remain a
// local matter and are made by dem/periodic_images), with the boundaries along each split axis at
// pebble-count quantiles. The outermost sub-domains reach to infinity, so every position has an
// owner. Pure geometry, no MPI: the halo exchange (halo_exchange.h) and the tests use it.
#include <array>
#include <string>
#include <vector>

#include "dem/domain.h"

namespace pebbledem::parallel {

struct Decomposition {
  std::array<int, 3> grid{1, 1, 1};          // sub-domains along x, y, z (1 on periodic axes)
  std::array<std::vector<double>, 3> cuts;   // interior boundaries per axis, grid[a] - 1, increasing [m]

  int ranks() const { return grid[0] * grid[1] * grid[2]; }
  // Rank of grid cell (i, j, k): x fastest.
  int rank_of(const std::array<int, 3>& cell) const { return (cell[2] * grid[1] + cell[1]) * grid[0] + cell[0]; }
  std::array<int, 3> cell_of(int rank) const;
  // The grid cell along `axis` that holds coordinate c (cuts are lower-inclusive).
  int slab_of(int axis, double c) const;
  int owner_of(double x, double y, double z) const;
  // Bounds of a rank's sub-domain along an axis (-inf / +inf at the ends).
  double lower(int rank, int axis) const;
  double upper(int rank, int axis) const;
  // The neighbouring rank along an axis (direction -1 or +1), or -1 at the end of the grid.
  int neighbour(int rank, int axis, int direction) const;
  std::string describe() const;  // "2 x 1 x 4 (x cuts at ...)"
};

// The grid for `ranks` sub-domains over the non-periodic axes of `box` that exchanges the least
// halo: of all factorisations, the one with the smallest total area of interior faces, among those
// whose sub-domains are at least `min_width` wide (the halo must come from the adjacent sub-domain
// only). Throws InputError when none fits (too many ranks for the bed).
std::array<int, 3> choose_grid(int ranks, const dem::Domain& box, const std::array<double, 3>& extent_lo,
                               const std::array<double, 3>& extent_hi, double min_width);

// Pebble counts in equal bins over [lo, hi) along one axis (clamped at the ends): the data the cuts
// are placed from; summed over ranks in a decomposed run.
struct AxisHistogram {
  double lo = 0, hi = 0;
  std::vector<double> counts;
  void add(double c);
};

// Cuts at the k/parts quantiles of the histogram (linear within a bin), then moved apart so that
// every interior sub-domain is at least min_width wide. Deterministic: the same histogram gives
// the same cuts on every rank.
std::vector<double> quantile_cuts(const AxisHistogram& histogram, int parts, double min_width);

}  // namespace pebbledem::parallel
