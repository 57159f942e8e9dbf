#pragma once
// Each wall's load from its contacts, summed exactly (common/exact_sum.h): the same bits whatever
// the order of the contacts in memory and however the bed is split between ranks (the loads are
// then summed over all of them). The loading programme reads the platen's load every step (peak,
// servo), so this is what keeps a decomposed run on the serial run's path.
#include <vector>

#include "dem/contact_list.h"
#include "dem/subdomain_exchange.h"
#include "dem/walls.h"

namespace pebbledem::dem {

// Replaces `loads` (one per wall) by the exact sums; over all ranks when `exchange` is given.
// Returns whether `locally_finite` holds on every rank (carried by the same reduction).
bool sum_wall_loads_exactly(const std::vector<PlaneWall>& walls, const WallContacts& contacts, SubdomainExchange* exchange,
                            std::vector<WallLoad>& loads, bool locally_finite = true);

}  // namespace pebbledem::dem
