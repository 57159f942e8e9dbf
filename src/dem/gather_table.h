#pragma once
// The order of each pebble's force sum (PairContacts::gather_start/gather_index and the runs of
// the pair list, PairConstants::first_start): every pair has its lower pebble along the
// orientation axis as `first` (dem/pair_orientation.h), so a pebble is `second` of the pairs with
// the partners below it and `first` of those with the partners above; its gather list (the first
// kind) and its run (the second kind) are both sorted by partner id, and the sum takes the gather
// list, then the run. That order (partners below by id, then partners above by id) depends only on
// positions and ids, not on how pebbles are ordered in memory (spatial re-sorts) or split between
// MPI ranks, so a decomposed run gives the serial run's bits. Sides of a pair that are not local (a halo copy of a
// pebble owned by another rank) get no entry: that rank sums them itself.
#include "dem/contact_list.h"
#include "dem/particles.h"

namespace pebbledem::dem {

// Sorts each run of the (first-sorted) pair list by partner id, then builds the gather table.
// Before the pairs carry any state: only `first` and `second` are permuted.
void build_gather_table(const ParticleStore& store, PairContacts& pairs);

}  // namespace pebbledem::dem
