#pragma once
// The pebble-wall contacts: Hertz-Mindlin with R* = R_pebble and m* = m_pebble (the wall is a
// plane of infinite mass), evaluated for every candidate of the wall list and stored per contact
// like the pairs' results, for the ordered sums per pebble (dem/contact_forces.h).
#include <cstddef>
#include <vector>

#include "dem/contact_list.h"
#include "dem/particles.h"
#include "dem/walls.h"

namespace pebbledem::dem {

struct ForceSettings;

// The walls' terms the kernel reads per contact: kWallTermCount columns of one value per wall,
// laid out once per force evaluation (a few walls: the table stays in L1).
inline constexpr std::size_t kWallTermCount = 9;
void fill_wall_terms(const std::vector<PlaneWall>& walls, std::vector<double>& terms);

// Wall contacts [begin, end): history and per-contact results. Without rolling resistance a
// branch-free vector loop (contacts apart run the same arithmetic with zero overlap and are masked
// to exact zeros, as the pair kernel); with it the plain loop. Both give the same bits.
void compute_wall_contacts(std::size_t begin, std::size_t end, const ParticleStore& store, const std::vector<PlaneWall>& walls,
                           const std::vector<double>& wall_terms, const ForceSettings& settings, double dt, WallContacts& contacts);

// Every wall contact, then each wall's normal load summed in contact order into `loads` (one per wall):
// the whole phase on its own, for tests and micro-benchmarks (the engine's loads are summed
// exactly: dem/wall_load_sum.h).
void compute_wall_forces(const ParticleStore& store, const std::vector<PlaneWall>& walls, const ForceSettings& settings,
                         double dt, WallContacts& contacts, std::vector<WallLoad>& loads);

}  // namespace pebbledem::dem
