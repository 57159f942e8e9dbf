#include "scenario/bed_geometry.h"

namespace pebbledem::scenario {

BedBox make_bed_box(const RunConfig& config, double top_z, double half_width_y, bool platen_active) {
  const double hx = config.bed.half_width_x_m;
  BedBox box;
  box.domain.lo = {-hx, -half_width_y, 0.0};
  box.domain.hi = {hx, half_width_y, top_z};
  box.domain.periodic = {config.bed.periodic_x, true, false};
  const double E = config.walls.E_Pa, nu = config.walls.poisson_ratio, mu = config.contact.wall_friction;
  if (!config.bed.periodic_x) {
    box.walls.push_back({"x_low", {1, 0, 0}, -hx, 0.0, E, nu, mu, true});
    box.walls.push_back({"x_high", {-1, 0, 0}, -hx, 0.0, E, nu, mu, true});
    box.frame.side_walls = {0, 1};
    box.frame.side_length_m = 2.0 * (2.0 * half_width_y);
  }
  box.frame.bottom = static_cast<int>(box.walls.size());
  box.walls.push_back({"bottom", {0, 0, 1}, 0.0, 0.0, E, nu, mu, true});
  box.frame.platen = static_cast<int>(box.walls.size());
  box.walls.push_back({"platen", {0, 0, -1}, -top_z, 0.0, E, nu, mu, platen_active});
  box.frame.area_m2 = (2.0 * hx) * (2.0 * half_width_y);
  return box;
}

}  // namespace pebbledem::scenario
