#pragma once
// Periodic boundaries through ghost images: pebbles within the cutoff of a periodic face get an
// image on the other side, so contacts across the boundary are computed by the same code as
// interior ones. The same ghost mechanism carries MPI halo copies in a decomposed run.
#include <array>
#include <cstdint>
#include <vector>

#include "dem/domain.h"
#include "dem/particles.h"

namespace pebbledem::dem {

using ImageOffset = std::array<std::int8_t, 3>;  // ghost = owner + offset * box length, per axis

// Moves owned pebbles that left a periodic axis back into [lo, hi).
void wrap_into_box(ParticleStore& store, const Domain& domain);

// Throws SimulationError if a periodic length of `domain` is not above 2 * cutoff (a pair would
// see two images of a pebble).
void check_periodic_lengths(const Domain& domain, double cutoff);

// Drops old ghosts and creates images of every pebble within `cutoff` of a periodic face (images
// of images near edges and corners too). Returns each ghost's offset, ghost k at size() + k.
// Throws SimulationError if a periodic length is not above 2 * cutoff (a pair would see two images).
std::vector<ImageOffset> build_periodic_ghosts(ParticleStore& store, const Domain& domain, double cutoff);
// The same on top of the ghosts already there (halo copies from other ranks, offset 0 in
// `offsets`, one per existing ghost): those get images too, appended to the store and `offsets`.
void append_periodic_ghosts(ParticleStore& store, const Domain& domain, double cutoff, std::vector<ImageOffset>& offsets);

// Refreshes ghost positions and velocities from their owners (every step between rebuilds). Halo
// copies (their own source) are left alone: the halo exchange refreshes them first.
void refresh_ghosts(ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>& offsets);
// The same for a caller already inside a parallel region: each thread its contiguous share, then
// a barrier. Outside a parallel region it runs on the calling thread.
void refresh_ghosts_shared(ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>& offsets);
// The ghosts [store.size() + begin, store.size() + end) only (one thread's share, no barrier).
void refresh_ghost_range(ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>& offsets, std::size_t begin,
                         std::size_t end);
// The ghosts at store entries entries[0 .. count) only (the time blocks' images of one slab).
void refresh_ghost_list(ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>& offsets,
                        const std::uint32_t* entries, std::size_t count);

}  // namespace pebbledem::dem
