#pragma once
// A small version of the paper's bed for tests: same physics, fewer pebbles in a narrower box.
#include "scenario/config.h"

namespace pebbledem::scenes {

inline scenario::RunConfig small_bed_config(std::size_t n = 600) {
  scenario::RunConfig c;
  c.source = "small-bed";
  c.bed.n_pebbles = n;
  c.bed.half_width_x_m = 6 * c.bed.radius_m;
  c.bed.half_width_y_m = 5 * c.bed.radius_m;
  c.pack.compaction_time_s = 1e-3;
  c.pack.max_relaxation_time_s = 0.01;
  c.load.max_stress_Pa = 2e6;
  c.load.platen_velocity_m_s = 0.05;
  c.output.stress_rows = 100;
  c.output.vtu_snapshots = 0;
  return c;
}

}  // namespace pebbledem::scenes
