#pragma once
// The kernel's inputs: the interleaved copy of every pebble's kinematics (KinematicsCopy,
// dem/contact_forces.h) and the staging of a block of pairs from it into the 24 contiguous arrays
// the vectorised kernel reads (StagedInput in dem/contact_forces.cpp). AVX-512 transposes where
// the CPU has them, scalar copies elsewhere: the same values either way.
#include <cstddef>
#include <cstdint>

#include "dem/particles.h"

namespace pebbledem::dem {

// Pairs a staged block holds: 24 arrays of kStage values, a pebble's 12 values of the copy for the
// first pebble, then for the second (x y z r vx vy vz Ce wx wy wz Cs).
inline constexpr std::size_t kStage = 128;
inline constexpr std::size_t kStagedValues = 12;

// The copy of entries [begin, end) (one thread's share), and its scalar form.
void fill_kinematics(const ParticleStore& s, std::size_t begin, std::size_t end, double* kin);
void fill_kinematics_scalar(const ParticleStore& s, std::size_t begin, std::size_t end, double* kin);
// Pairs [begin, end) (at most kStage) staged into `out`, pair k at k - begin; the seconds' copies
// of the pairs kPrefetchStage ahead are prefetched up to pair `prefetch_limit` (0: none).
void stage_pairs(const double* kin, const std::uint32_t* first, const std::uint32_t* second, std::size_t begin,
                 std::size_t end, double* out, std::size_t prefetch_limit);

}  // namespace pebbledem::dem
