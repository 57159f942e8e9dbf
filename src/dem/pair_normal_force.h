#pragma once
// A pair's normal force, for the outputs (rows, contact lists, snapshots, crushing) and the
// rolling resistance: the part of its last total force along the normal, F . n, with n the unit
// vector from second to first at the positions that force was computed at (the kernel keeps no
// normal force: dem/contact_results.h). At a settled state those are the store's positions; the
// rolling torques, taken right after the kernel, see them too. It differs from the kernel's own
// normal part by the rounding of F's tangential part projected back (some 1e-16 of |F|), and it
// is the same for any number of threads or ranks (F and the positions are).
#include <cmath>
#include <cstddef>

#include "dem/contact_list.h"
#include "dem/particles.h"

namespace pebbledem::dem {

// Signed [N]: positive presses the pebbles apart; exactly 0 for a pair apart (its force is).
inline double pair_normal_force(const ParticleStore& s, const PairContacts& pairs, std::size_t k) {
  if (!(pairs.overlap[k] > 0.0)) return 0.0;
  const std::size_t i = pairs.first[k], j = pairs.second[k];
  const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j];
  const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
  return (pairs.force_x[k] * dx + pairs.force_y[k] * dy + pairs.force_z[k] * dz) / d;
}

// Whether pair k touched at its last evaluation (its overlap is masked to 0 when apart).
inline bool pair_touching(const PairContacts& pairs, std::size_t k) { return pairs.overlap[k] > 0.0; }

}  // namespace pebbledem::dem
