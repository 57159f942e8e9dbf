#include "dem/wall_load_sum.h"

namespace pebbledem::dem {

bool sum_wall_loads_exactly(const std::vector<PlaneWall>& walls, const WallContacts& c, SubdomainExchange* exchange,
                            std::vector<WallLoad>& loads, bool locally_finite) {
  const std::size_t n_walls = walls.size();
  // Per wall: normal, tangential x, y, z. Reused between steps (no allocation in the time loop).
  thread_local std::vector<ExactSum> sums;
  thread_local std::vector<std::uint64_t> counts;
  sums.assign(4 * n_walls, ExactSum{});
  counts.assign(n_walls + 1, 0);
  counts[n_walls] = locally_finite ? 0 : 1;  // ranks with a non-finite force or velocity
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.normal_force[k] == 0.0 && c.force_x[k] == 0.0) continue;
    const std::size_t w = c.wall[k];
    const Vec3& n = walls[w].normal;
    // The same terms as the plain sum in contact_forces.cpp: what the bed exerts on the wall.
    const double along = c.force_x[k] * n.x + c.force_y[k] * n.y + c.force_z[k] * n.z;
    sums[4 * w].add(along);
    sums[4 * w + 1].add(-(c.force_x[k] - along * n.x));
    sums[4 * w + 2].add(-(c.force_y[k] - along * n.y));
    sums[4 * w + 3].add(-(c.force_z[k] - along * n.z));
    ++counts[w];
  }
  if (exchange) exchange->sum(sums, counts);
  loads.assign(n_walls, WallLoad{});
  for (std::size_t w = 0; w < n_walls; ++w) {
    loads[w].normal = sums[4 * w].value();
    loads[w].tangential_x = sums[4 * w + 1].value();
    loads[w].tangential_y = sums[4 * w + 2].value();
    loads[w].tangential_z = sums[4 * w + 3].value();
    loads[w].contacts = counts[w];
  }
  return counts[n_walls] == 0;
}

}  // namespace pebbledem::dem
