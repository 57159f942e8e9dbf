#pragma once
// Each wall's load from its contacts, summed exactly (common/exact_sum.h): the same bits whatever
// the order of the contacts in memory and however the bed is split between ranks (the loads are
// then summed over all of them). The loading programme reads the walls' normal loads every step
// (peak, servo, the work of the walls), so this is what keeps a decomposed run on the serial run's
// path. Nothing steers on the tangential loads: they are summed when asked for (a sample row).
#include <vector>

#include "dem/contact_list.h"
#include "dem/subdomain_exchange.h"
#include "dem/walls.h"

namespace pebbledem::dem {

// Replaces `loads` (one per wall) by the exact sums of the normal loads and the contact counts;
// over all ranks when `exchange` is given. Returns whether `locally_finite` holds on every rank
// (carried by the same reduction).
bool sum_wall_loads_exactly(const std::vector<PlaneWall>& walls, const WallContacts& contacts, SubdomainExchange* exchange,
                            std::vector<WallLoad>& loads, bool locally_finite = true);

// sum_wall_loads_exactly in two halves, for a caller that reduces over the ranks itself (with the
// other messages of a step's end, Simulation::compute_forces): this rank's sums and counts, one
// each a wall, then a last count that is 1 where `locally_finite` fails; and the loads from the
// (reduced) sums, returning whether that last count is 0.
void local_wall_load_sums(const std::vector<PlaneWall>& walls, const WallContacts& contacts, bool locally_finite,
                          std::vector<ExactSum>& sums, std::vector<std::uint64_t>& counts);
// Adds the normal loads and counts of contacts [begin, end) to `sums` and `counts` (one a wall):
// the time blocks' sums of a slab's contacts at a step. Exact, so in any order.
void add_wall_load_terms(const std::vector<PlaneWall>& walls, const WallContacts& contacts, std::size_t begin, std::size_t end,
                         std::vector<ExactSum>& sums, std::vector<std::uint64_t>& counts);
bool wall_loads_from_sums(const std::vector<ExactSum>& sums, const std::vector<std::uint64_t>& counts, std::vector<WallLoad>& loads);

// The tangential load on each wall (what the bed exerts in the wall's plane) [N], summed exactly
// over its contacts, over all ranks when `exchange` is given (collective: every rank calls it).
std::vector<Vec3> sum_wall_shear_exactly(const std::vector<PlaneWall>& walls, const WallContacts& contacts,
                                         SubdomainExchange* exchange);

}  // namespace pebbledem::dem
