#pragma once
// Pebbles and contact history as flat arrays of doubles, for MPI messages (migration, gathers):
// every per-pebble array of the store and the pebble's rebuild reference, and history entries
// keyed by stable ids. Ids travel as doubles (exact below 2^53).
#include <cstddef>
#include <vector>

#include "dem/neighbor_search.h"
#include "dem/particles.h"

namespace pebbledem::parallel {

inline constexpr std::size_t kPebbleRecord = 27;   // doubles per pebble
inline constexpr std::size_t kHistoryRecord = 5;   // doubles per history entry: key, other, spring x y z

// Appends owned pebble i; x0/y0/z0 (the rebuild reference, may be null) are indexed like the store.
void pack_pebble(const dem::ParticleStore& s, std::size_t i, const std::vector<double>* x0, const std::vector<double>* y0,
                 const std::vector<double>* z0, std::vector<double>& out);
// Appends the pebble of a record as an owned pebble (the store has no ghosts), and its reference.
void unpack_pebble(const double* record, dem::ParticleStore& s, std::vector<double>* x0, std::vector<double>* y0,
                   std::vector<double>* z0);

// History as entries: pairs (first id, other id, spring) and walls (pebble id, wall, spring).
struct HistoryEntries {
  std::vector<double> pairs, walls;
};
void append_entries(const dem::HistorySnapshot& h, HistoryEntries& out);
// A snapshot over ids [0, id_bound) from entries (duplicates allowed: the first found is used).
dem::HistorySnapshot snapshot_from_entries(const HistoryEntries& entries, std::size_t id_bound);

}  // namespace pebbledem::parallel
