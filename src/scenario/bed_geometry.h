#pragma once
// The paper's oedometer box (Van Lew et al. 2015 §3.4): side walls at x = +-half_width_x (or
// periodic x), periodic y = +-half_width_y, a bottom wall at z = 0 and a top wall, the platen.
#include <vector>

#include "analysis/bed_sample.h"
#include "dem/domain.h"
#include "dem/walls.h"
#include "scenario/config.h"

namespace pebbledem::scenario {

struct BedBox {
  dem::Domain domain;
  std::vector<dem::PlaneWall> walls;  // x_low, x_high (unless periodic x), bottom, platen
  analysis::OedometerFrame frame;
};

// A box of height top_z with the platen there (active or not), the y extent given explicitly so
// that packing can start from an expanded one.
BedBox make_bed_box(const RunConfig& config, double top_z, double half_width_y, bool platen_active);

// The platen's z position from its wall (normal -z, plane -z = offset).
inline double platen_z(const dem::PlaneWall& platen) { return -platen.offset; }
inline void set_platen_z(dem::PlaneWall& platen, double z) { platen.offset = -z; }
// The platen's stress [Pa] from the walls' loads of a step (0 without a platen).
inline double platen_stress(const std::vector<dem::WallLoad>& loads, const analysis::OedometerFrame& frame) {
  return frame.platen >= 0 && frame.platen < static_cast<int>(loads.size())
             ? loads[static_cast<std::size_t>(frame.platen)].normal / frame.area_m2
             : 0.0;
}

}  // namespace pebbledem::scenario
