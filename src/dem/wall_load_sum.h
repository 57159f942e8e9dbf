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

// The tangential load on each wall (what the bed exerts in the wall's plane) [N], summed exactly
// over its contacts, over all ranks when `exchange` is given (collective: every rank calls it).
std::vector<Vec3> sum_wall_shear_exactly(const std::vector<PlaneWall>& walls, const WallContacts& contacts,
                                         SubdomainExchange* exchange);

}  // namespace pebbledem::dem
