#include "dem/wall_load_sum.h"

#include <algorithm>

namespace pebbledem::dem {
namespace {

// Whether contact k carries a load (apart contacts are exact zeros).
bool loaded(const WallContacts& c, std::size_t k) { return c.normal_force[k] != 0.0 || c.force_x[k] != 0.0; }

// What contact k exerts on its wall along the wall's normal: minus the force the wall exerts.
double along_normal(const WallContacts& c, std::size_t k, const Vec3& n) {
  return c.force_x[k] * n.x + c.force_y[k] * n.y + c.force_z[k] * n.z;
}

}  // namespace

void add_wall_load_terms(const std::vector<PlaneWall>& walls, const WallContacts& c, std::size_t begin, std::size_t end,
                         std::vector<ExactSum>& sums, std::vector<std::uint64_t>& counts) {
  const std::size_t n_walls = walls.size();
  thread_local std::vector<std::vector<double>> terms;  // per wall, reused between steps
  terms.resize(std::max(terms.size(), n_walls));
  for (std::size_t w = 0; w < n_walls; ++w) terms[w].clear();
  for (std::size_t k = begin; k < end; ++k) {
    if (!loaded(c, k)) continue;
    const std::size_t w = c.wall[k];
    terms[w].push_back(along_normal(c, k, walls[w].normal));
    ++counts[w];
  }
  // Each wall's terms binned by exponent (ExactSum::add_terms): the same exact sum as one add()
  // a term, in about a third of the time (perf gave add() 1.6 % of a bed A.1 cycle).
  for (std::size_t w = 0; w < n_walls; ++w) sums[w].add_terms(terms[w].data(), terms[w].size());
}

void local_wall_load_sums(const std::vector<PlaneWall>& walls, const WallContacts& c, bool locally_finite, std::vector<ExactSum>& sums,
                          std::vector<std::uint64_t>& counts) {
  const std::size_t n_walls = walls.size();
  sums.assign(n_walls, ExactSum{});
  counts.assign(n_walls + 1, 0);
  counts[n_walls] = locally_finite ? 0 : 1;  // ranks with a non-finite force or velocity
  add_wall_load_terms(walls, c, 0, c.size(), sums, counts);
}

bool wall_loads_from_sums(const std::vector<ExactSum>& sums, const std::vector<std::uint64_t>& counts, std::vector<WallLoad>& loads) {
  const std::size_t n_walls = sums.size();
  loads.assign(n_walls, WallLoad{});
  for (std::size_t w = 0; w < n_walls; ++w) loads[w].normal = sums[w].value(), loads[w].contacts = counts[w];
  return counts[n_walls] == 0;
}

bool sum_wall_loads_exactly(const std::vector<PlaneWall>& walls, const WallContacts& c, SubdomainExchange* exchange,
                            std::vector<WallLoad>& loads, bool locally_finite) {
  // Reused between steps (no allocation in the time loop).
  thread_local std::vector<ExactSum> sums;
  thread_local std::vector<std::uint64_t> counts;
  local_wall_load_sums(walls, c, locally_finite, sums, counts);
  if (exchange) exchange->sum(sums, counts);
  return wall_loads_from_sums(sums, counts, loads);
}

std::vector<Vec3> sum_wall_shear_exactly(const std::vector<PlaneWall>& walls, const WallContacts& c, SubdomainExchange* exchange) {
  const std::size_t n_walls = walls.size();
  std::vector<ExactSum> sums(3 * n_walls);
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!loaded(c, k)) continue;
    const std::size_t w = c.wall[k];
    const Vec3& n = walls[w].normal;
    const double along = along_normal(c, k, n);
    sums[3 * w].add(-(c.force_x[k] - along * n.x));
    sums[3 * w + 1].add(-(c.force_y[k] - along * n.y));
    sums[3 * w + 2].add(-(c.force_z[k] - along * n.z));
  }
  if (exchange) exchange->sum(sums, {});
  std::vector<Vec3> shear(n_walls);
  for (std::size_t w = 0; w < n_walls; ++w) shear[w] = {sums[3 * w].value(), sums[3 * w + 1].value(), sums[3 * w + 2].value()};
  return shear;
}

}  // namespace pebbledem::dem
