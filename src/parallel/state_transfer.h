#pragma once
// Moving a decomposed run's state to and from one place: a checkpoint of a run on N ranks that a
// run on any number of ranks resumes, and the final pebbles for particles.csv. The gathered state
// is the serial form without lists (dem/simulation_state.h: is_list_free): every owned pebble,
// sorted by id, with its rebuild reference, and the contact history by ids; a Simulation made from
// it rebuilds its lists without touching positions or the reference, and goes on bit for bit.
// Collective over MPI_COMM_WORLD; built without MPI (one rank) they work on the local state.
#include <vector>

#include "analysis/bed_sample.h"
#include "dem/simulation_state.h"

namespace pebbledem::parallel {

// The whole bed as a list-free state on rank 0 (other ranks get an empty state). Pebbles held by
// several ranks (a state saved before the bed was split) are taken once.
dem::SimulationState gather_state(const dem::SimulationState& local);

// This rank's share of a list-free state that every rank holds whole (a checkpoint read for a
// resume on several ranks): a contiguous block of its pebbles with their rebuild reference and the
// contact history that names them. `force_rebuild` is cleared, so that the Simulation made from it
// builds no list on the block alone and keeps the history for its split
// (Simulation::redistribute without `replicated`, which sends every pebble to its rank).
dem::SimulationState block_of_state(dem::SimulationState whole, int rank, int ranks);


// Every rank's touching contacts on rank 0, sorted as analysis::touching_contacts sorts them.
std::vector<analysis::ContactRecord> gather_contacts(const std::vector<analysis::ContactRecord>& local);

}  // namespace pebbledem::parallel
