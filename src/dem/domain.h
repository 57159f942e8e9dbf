#pragma once
// The simulation box: bounds per axis and which axes are periodic. Non-periodic axes are closed by
// walls (dem/walls.h); their bounds only bound the search grid. Periodic lengths may change in time
// (the packing's compaction shrinks the periodic y extent), so ghost images store integer image
// offsets, not absolute shifts.
#include <array>

namespace pebbledem::dem {

struct Domain {
  std::array<double, 3> lo{0, 0, 0};
  std::array<double, 3> hi{0, 0, 0};
  std::array<bool, 3> periodic{false, false, false};

  double length(int axis) const { return hi[axis] - lo[axis]; }
};

}  // namespace pebbledem::dem
