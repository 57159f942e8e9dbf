#pragma once
// What a Simulation needs from the rest of the bed when the box is split into sub-domains, one per
// MPI rank (src/parallel/halo_exchange.* implements it; a serial run has none). The engine stays
// free of MPI: it calls these hooks at the rebuild of its lists, before each force evaluation and
// where it reduces a value over the whole bed.
//
// The contract that makes a decomposed run give the same bits as a serial one (docs/scaling.md):
// each rank computes every pair that touches one of its pebbles (both ranks of a pair across a
// sub-domain face compute it, with the same inputs, so with the same result), a pebble's force is
// summed over its pairs in an order fixed by positions and ids (dem/gather_table.h), a pair is
// always listed the same way round and a pair across a periodic face computed in the same frame
// (dem/pair_orientation.h), and every reduction is exact (common/exact_sum.h).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/exact_sum.h"
#include "dem/particles.h"
#include "dem/periodic_images.h"

namespace pebbledem::dem {

struct HistorySnapshot;

// Per owned pebble data that a pebble moving to another rank takes with it besides the store's
// own arrays: the rebuild reference (positions at the last rebuild, for the displacement criterion)
// when the lists are rebuilt without resetting it.
struct RebuildReference {
  std::vector<double>* x0 = nullptr;
  std::vector<double>* y0 = nullptr;
  std::vector<double>* z0 = nullptr;
};

class SubdomainExchange {
 public:
  virtual ~SubdomainExchange() = default;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  // Whether the sub-domains divide this axis (its length is then fixed: the boundaries and a
  // split periodic axis's end faces are in the box's frame).
  virtual bool splits_axis(int axis) const = 0;

  // At a rebuild, with no ghosts in the store and periodic axes wrapped: owned pebbles that lie
  // outside this rank's sub-domain leave for their new rank, with the contact history that
  // involves them (`history` is merged with what arrives) and, when `reference` is given, their
  // rebuild reference. With `replicated`, every rank holds the whole bed (a fresh start or a
  // gathered checkpoint): each keeps its own pebbles and drops the rest, no message is sent.
  // May move the sub-domain boundaries first (load balance), by `work_seconds`: this rank's
  // force and integration time so far, waiting excluded (Simulation::phase_times).
  virtual void migrate(ParticleStore& store, HistorySnapshot& history, const RebuildReference* reference,
                       bool replicated, double work_seconds) = 0;
  // After migrate, with no ghosts: appends a halo copy (ParticleStore::add_halo, offset {0,0,0} in
  // `offsets`) of every remote pebble within `cutoff` of this sub-domain.
  virtual void build_halo(ParticleStore& store, double cutoff, std::vector<ImageOffset>& offsets) = 0;
  // Every step between rebuilds, before the forces: positions and velocities of the halo copies.
  virtual void refresh_halo(ParticleStore& store) = 0;
  // Any per-entry field (`components` values per store entry, owned entries filled): the halo
  // copies' values from their ranks, as refresh_halo does for positions.
  virtual void exchange_field(std::vector<double>& values, int components) = 0;

  // Reductions over all ranks; every rank gets the same result.
  virtual double max(double value) = 0;
  // The same, split so that other messages can go out in between (one in flight at a time).
  virtual void begin_max(double value) = 0;
  virtual double end_max() = 0;
  virtual bool any(bool value) = 0;
  virtual std::uint64_t sum(std::uint64_t value) = 0;
  // Sums accumulators and counters elementwise in place.
  virtual void sum(std::span<ExactSum> sums, std::span<std::uint64_t> counts) = 0;
  // The end of a step that drifted ahead (Simulation::StepEnd::next_drifted), whose pebbles are
  // already where the next step's forces need them: sum(sums, counts), the largest `value` over
  // all ranks (returned) and the next step's refresh_halo(store), in one meeting of the ranks
  // where they share memory.
  virtual double sum_max_and_refresh(std::span<ExactSum> sums, std::span<std::uint64_t> counts, double value,
                                     ParticleStore& store) = 0;
  // The lowest rank's message that is not empty (empty when all are): one verdict everywhere.
  virtual std::string first_message(const std::string& local) = 0;
};

}  // namespace pebbledem::dem
