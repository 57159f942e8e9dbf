#pragma once
// Which pebble of a pair the half list holds as `first` (raw: in its own frame) and which as
// `second` (the other, or the periodic image of it that is near): the lower one along the
// orientation axis. Every pair then points up that axis, so that time blocks can cut the bed into
// slabs across it whose pairs reach only the slab above (dem/time_blocks.h): a slab's kernel needs
// its own and the next slab's positions, its sums its own and the previous slab's kernel, and the
// wavefront that takes them moves one slab a step, not two, holding half the slabs in cache.
//
// The rule reads only what every run has alike, whatever its threads, memory order or split between
// MPI ranks: the pebbles' positions at the last fresh list build (the rebuild reference, which a
// restored or split run keeps: Simulation::rebuild_neighbors), their ids, and which periodic image
// the partner is. So every run lists each pair the same way round and gets the same bits. The
// decision of the two scans that see a pair (from each pebble, to the other or its image) must be
// exactly opposite, or the pair would be listed twice or not at all; comparing the image's own
// coordinate with the pebble's would not be (x_q - L - x_p and x_p + L - x_q round apart), so an
// image across a face of the axis decides by the side it lies on, and only raw coordinates, which
// compare exactly, are compared.
#include <cstdint>

#include "dem/domain.h"

namespace pebbledem::dem {

// The orientation axis of a box: its longest (the first of equals). Time blocks cut the bed across
// it, where the most slabs fit.
inline int orientation_axis(const Domain& domain) {
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (domain.length(a) > domain.length(axis)) axis = a;
  return axis;
}

// Whether the pair of pebble p (raw, id `id_p`, coordinate `c_p` along the orientation axis) and
// the entry q (id `id_q`, coordinate `c_q`, an image `image_q` periods along the axis away from its
// pebble: 0 for a raw pebble or an image across the other axes only) is listed from p. A pebble
// and its own image are never a pair.
inline bool listed_from(std::uint32_t id_p, double c_p, std::uint32_t id_q, double c_q, int image_q) {
  return (id_p != id_q) & ((image_q > 0) | ((image_q == 0) & ((c_p < c_q) | ((c_p == c_q) & (id_p < id_q)))));
}

}  // namespace pebbledem::dem
