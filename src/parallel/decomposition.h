#pragma once
// The split of the box into one sub-domain per rank: a grid of sub-domains along any of the box's
// axes, with the boundaries along each split axis at pebble-count quantiles. Along a non-periodic
// axis the outermost sub-domains reach to infinity, so every position has an owner; along a split
// periodic axis they end at the box faces and are neighbours across the wrap (the halo crosses it
// raw, docs/scaling.md). Pure geometry, no MPI: the halo exchange (halo_exchange.h) and the tests
// use it.
#include <array>
#include <string>
#include <vector>

#include "dem/domain.h"

namespace pebbledem::parallel {

struct Decomposition {
  std::array<int, 3> grid{1, 1, 1};          // sub-domains along x, y, z
  std::array<std::vector<double>, 3> cuts;   // interior boundaries per axis, grid[a] - 1, increasing [m]
  // Periodic axes and their box bounds: a split periodic axis wraps (its end sub-domains are
  // neighbours) and its end sub-domains stop at the faces.
  std::array<bool, 3> periodic{false, false, false};
  std::array<double, 3> box_lo{0, 0, 0}, box_hi{0, 0, 0};

  int ranks() const { return grid[0] * grid[1] * grid[2]; }
  // Rank of grid cell (i, j, k): x fastest.
  int rank_of(const std::array<int, 3>& cell) const { return (cell[2] * grid[1] + cell[1]) * grid[0] + cell[0]; }
  std::array<int, 3> cell_of(int rank) const;
  // The grid cell along `axis` that holds coordinate c (cuts are lower-inclusive).
  int slab_of(int axis, double c) const;
  int owner_of(double x, double y, double z) const;
  // Bounds of a rank's sub-domain along an axis (-inf / +inf at the ends of a non-periodic axis,
  // the box faces at those of a periodic one).
  double lower(int rank, int axis) const;
  double upper(int rank, int axis) const;
  // The neighbouring rank along an axis (direction -1 or +1), or -1 at the end of the grid of a
  // non-periodic axis; across the wrap on a split periodic axis.
  int neighbour(int rank, int axis, int direction) const;
  std::string describe() const;  // "2 x 1 x 4 (x cuts at ...)"
};

// How a run may be split ([parallel] in the configuration).
struct GridRequest {
  std::array<int, 3> grid{0, 0, 0};  // sub-domains per axis; 0 = chosen (all three 0: the whole grid chosen)
  bool split_periodic = true;        // periodic axes may be split
};

// The grid for `ranks` sub-domains over the axes of `box` that exchanges the least halo: of all
// factorisations that match `request`, the one with the smallest total area of faces between
// sub-domains (p - 1 planes across a non-periodic axis split p ways, p across a periodic one: the
// wrap is a face too), among those whose sub-domains are at least `min_width` wide (the halo must
// come from the adjacent sub-domain only). Ties go to the earlier axes split least. Throws
// InputError when none fits (too many ranks for the bed, or a requested grid that does not match
// the rank count or the bed).
std::array<int, 3> choose_grid(int ranks, const dem::Domain& box, const std::array<double, 3>& extent_lo,
                               const std::array<double, 3>& extent_hi, double min_width, const GridRequest& request = {});

// How the sub-domain boundaries follow the run ([parallel] balance and max_imbalance).
struct LoadBalance {
  // time: each rank's pebbles weigh what a pebble cost that rank since the last balance (its force
  // and integration seconds, waiting excluded, over its pebble count), as LAMMPS's `balance weight
  // time`: a rank on a slower core (a shared or virtual machine, a busier node) gets fewer
  // pebbles. count: every pebble weighs 1. The results do not depend on the boundaries (the
  // split-run contract, dem/subdomain_exchange.h), so neither does anything but the speed.
  enum class By { time, count };
  By by = By::time;
  // The boundaries move when the largest rank's share (of the time or the count) passes this
  // multiple of the mean.
  double max_imbalance = 1.05;
};

// Pebble weights (counts, or seconds with LoadBalance::By::time) in equal bins over [lo, hi) along
// one axis (clamped at the ends): the data the cuts are placed from; summed over ranks in a
// decomposed run.
struct AxisHistogram {
  double lo = 0, hi = 0;
  std::vector<double> counts;
  void add(double c, double weight = 1.0);
};

// Cuts at the k/parts quantiles of the histogram (linear within a bin), then moved apart so that
// every interior sub-domain is at least min_width wide; with `closed_ends` (a periodic axis, whose
// end sub-domains stop at the histogram's bounds) the end sub-domains too. Deterministic: the same
// histogram gives the same cuts on every rank.
std::vector<double> quantile_cuts(const AxisHistogram& histogram, int parts, double min_width, bool closed_ends = false);

}  // namespace pebbledem::parallel
