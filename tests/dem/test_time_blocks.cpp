// Time blocks (dem/time_blocks.h, Simulation::advance): the schedule takes every action once and
// only when the rules allow it, and a bed stepped in blocks ends with the bits of the same bed
// stepped one plain step at a time: every pebble's state, every spring, the wall loads. A block
// that let a slab's kernel read a neighbour that had drifted on, summed before a shared pair was
// computed, moved the walls wrongly, summed a wall load twice or skipped a look-ahead drift would
// change a bit in the first step, which the vibrating bed then grows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include <omp.h>

#include "dem/simulation.h"
#include "dem/time_blocks.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace dem_time_blocks_test {
using namespace pebbledem;
using StepEnd = dem::Simulation::StepEnd;

// --- The schedule ---

// Replays a schedule's actions against the rules, kept here apart from BlockSchedule's own: every
// pair joins a slab and itself or the slab above (the pairs point up the axis), a kernel computes
// its slab's pairs (as first), and the sums read every pair of the slab and then drift it on.
struct Referee {
  std::size_t slabs, levels;
  bool ring;
  std::vector<std::size_t> level;
  std::vector<bool> kernel_done;
  std::map<std::pair<std::size_t, std::size_t>, int> kernels, sums;
  std::size_t broken = 0;
  static constexpr std::size_t kNone = SIZE_MAX;
  Referee(std::size_t s, bool r, std::size_t l) : slabs(s), levels(l), ring(r), level(s, 0), kernel_done(s, false) {}
  std::size_t above(std::size_t s) const { return s + 1 < slabs ? s + 1 : ring ? 0 : kNone; }
  std::size_t below(std::size_t s) const { return s > 0 ? s - 1 : ring ? slabs - 1 : kNone; }
  void kernel(std::size_t s, std::size_t k) {
    ++kernels[{s, k}];
    if (k != level[s] || kernel_done[s]) ++broken;
    // It reads the slab above at step k (not drifted on, not behind), and overwrites the pairs'
    // results of step k - 1, which that slab's sums (and its own) have read.
    if (above(s) != kNone && level[above(s)] != k) ++broken;
    kernel_done[s] = true;
  }
  void sum(std::size_t s, std::size_t k) {
    ++sums[{s, k}];
    if (k != level[s] || !kernel_done[s]) ++broken;
    // The pairs with the slab below computed for step k and not yet for k + 1; its kernel, which
    // reads this slab, done before this slab drifts on.
    if (const std::size_t b = below(s); b != kNone && !((level[b] == k && kernel_done[b]) || (level[b] == k + 1 && !kernel_done[b])))
      ++broken;
    kernel_done[s] = false, ++level[s];
  }
};

TEST(TimeBlocks, TheScheduleTakesEveryActionOnceAndOnlyWhenAllowed) {
  for (bool ring : {true, false})
    for (std::size_t slabs : {3, 4, 5, 7, 20, 33, 160})
      for (std::size_t levels : {1, 2, 3, 8, 16})
        for (std::size_t tile : {std::size_t{1}, std::size_t{3}, dem::BlockSchedule::kDefaultTile, slabs}) {
          Referee referee(slabs, ring, levels);
          dem::BlockSchedule(slabs, ring, levels, tile)
              .run([&](std::size_t s, std::size_t k) { referee.kernel(s, k); }, [&](std::size_t s, std::size_t k) { referee.sum(s, k); });
          SCOPED_TRACE(::testing::Message() << slabs << " slabs, ring " << ring << ", " << levels << " levels, tiles of " << tile);
          EXPECT_EQ(referee.broken, 0u);
          EXPECT_EQ(referee.kernels.size(), slabs * levels);
          EXPECT_EQ(referee.sums.size(), slabs * levels);
          for (const auto& [key, count] : referee.kernels) EXPECT_EQ(count, 1);
          for (const auto& [key, count] : referee.sums) EXPECT_EQ(count, 1);
          for (std::size_t s = 0; s < slabs; ++s) EXPECT_EQ(referee.level[s], levels);
        }
}

// The share of a slab's steps whose kernel comes within `within` actions of its kernel of the step
// before.
double near_share(std::size_t slabs, std::size_t levels, std::size_t tile, std::size_t within) {
  std::vector<std::size_t> last(slabs, SIZE_MAX);
  std::size_t action = 0, near = 0, far = 0;
  dem::BlockSchedule(slabs, true, levels, tile)
      .run(
          [&](std::size_t s, std::size_t) {
            if (last[s] != SIZE_MAX) (action - last[s] <= within ? near : far) += 1;
            last[s] = action++;
          },
          [&](std::size_t, std::size_t) { ++action; });
  std::printf("[ measured ] tiles of %zu: %zu of %zu steps' kernels within %zu actions\n", tile, near, near + far, within);
  return static_cast<double>(near) / static_cast<double>(near + far);
}

TEST(TimeBlocks, TheWavefrontKeepsASlabsStepsCloseTogether) {
  // What the blocks are for: between two actions on one slab, few other slabs are touched, so its
  // data is still in cache. In the wavefront one front of 2 x levels actions comes between a
  // slab's kernels (a wavefront two slabs a step, as pairs pointing both ways would need, puts
  // two); in tiles of T front positions, the next tile's T fronts at every level (2 x levels x T
  // actions); around a ring's seam more.
  const std::size_t slabs = 400, levels = 8;
  for (std::size_t tile : {std::size_t{1}, dem::BlockSchedule::kDefaultTile}) {
    const std::size_t within = 2 * levels * tile + 4;
    EXPECT_GT(near_share(slabs, levels, tile, within), 0.9) << "tiles of " << tile;
    // Taken level by level over the whole bed (plain steps' order), every visit comes a bed later.
    EXPECT_LT(near_share(slabs, levels, slabs, within), 0.1);
  }
}

// --- The engine ---

// A periodic strip of pebbles between a bottom wall and a descending platen: a jittered lattice,
// slightly overlapping, with moduli that differ from pebble to pebble and random velocities (so
// that the lists are rebuilt several times in the run); long along y, so that it makes many slabs.
struct Bed {
  dem::ParticleStore store;
  dem::Domain domain;
  std::vector<dem::PlaneWall> walls;
};

Bed strip(std::size_t nx, std::size_t ny, std::size_t nz, double speed_m_s) {
  stats::RandomStream rng(11);
  const double r = 2.5e-4, spacing = 1.996 * r;
  Bed b;
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        const double jitter = 0.01 * r;
        const dem::Vec3 at{(static_cast<double>(i) + 0.5) * spacing + rng.uniform(-jitter, jitter),
                           (static_cast<double>(j) + 0.5) * spacing + rng.uniform(-jitter, jitter),
                           r + static_cast<double>(k) * spacing + rng.uniform(0, jitter)};
        const std::size_t p = b.store.add(at, r * rng.uniform(0.98, 1.02), 3440, 90e9 * rng.uniform(0.1, 0.4), 0.24);
        b.store.vx[p] = speed_m_s * rng.uniform(-1, 1), b.store.vy[p] = speed_m_s * rng.uniform(-1, 1);
        b.store.vz[p] = speed_m_s * rng.uniform(-1, 1);
        b.store.wx[p] = rng.uniform(-100, 100);
      }
  b.domain.lo = {0, 0, 0};
  b.domain.hi = {static_cast<double>(nx) * spacing, static_cast<double>(ny) * spacing, static_cast<double>(nz + 1) * spacing};
  b.domain.periodic = {true, true, false};
  dem::PlaneWall bottom;
  bottom.name = "bottom", bottom.normal = {0, 0, 1}, bottom.offset = 0;
  dem::PlaneWall platen;
  platen.name = "platen", platen.normal = {0, 0, -1};
  platen.offset = -(2.0 * r + static_cast<double>(nz - 1) * spacing), platen.velocity = 0.05;
  b.walls = {bottom, platen};
  return b;
}

dem::Simulation make(const Bed& b, std::size_t block_steps) {
  dem::SimulationSettings settings;
  settings.timestep_s = 2e-8;
  settings.skin_m = 0.05 * 2.5e-4;
  settings.forces.damping_factor = 0.3;
  settings.time_block_steps = block_steps;
  return dem::Simulation(b.store, b.domain, b.walls, settings);
}

// Everything that carries a run on, by pebble id and by pair of ids (memory orders differ).
std::vector<double> state_of(const dem::Simulation& sim) {
  const auto& s = sim.particles();
  std::vector<std::size_t> at(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) at[s.id[i]] = i;
  std::vector<double> v;
  for (std::size_t id = 0; id < s.size(); ++id)
    for (const auto* a : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz, &s.fx, &s.fy, &s.fz, &s.tx, &s.ty, &s.tz})
      v.push_back((*a)[at[id]]);
  const auto& c = sim.pair_contacts();
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<double>> springs;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.shear_x[k] != 0 || c.shear_y[k] != 0 || c.shear_z[k] != 0 || c.overlap[k] != 0)
      springs[{s.pebble_id(c.first[k]), s.pebble_id(c.second[k])}] = {c.shear_x[k], c.shear_y[k], c.shear_z[k], c.overlap[k],
                                                                      c.force_x[k], c.force_y[k], c.force_z[k]};
  for (const auto& [key, values] : springs) v.insert(v.end(), values.begin(), values.end());
  for (const auto& load : sim.wall_loads()) v.push_back(load.normal), v.push_back(static_cast<double>(load.contacts));
  for (const auto& w : sim.walls()) v.push_back(w.offset);
  v.push_back(sim.time());
  return v;
}

std::size_t differing_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return SIZE_MAX;
  std::size_t d = 0;
  for (std::size_t k = 0; k < a.size(); ++k) d += std::memcmp(&a[k], &b[k], sizeof(double)) != 0;
  return d;
}

TEST(TimeBlocks, BlocksGiveThePlainStepsBits) {
  const Bed bed = strip(4, 40, 4, 0.5);  // 640 pebbles, about 17 slabs around the ring
  const std::uint64_t steps = 1200;
  dem::Simulation plain = make(bed, 1);
  for (std::uint64_t k = 0; k < steps; ++k) plain.step(k + 1 < steps ? StepEnd::next_drifted : StepEnd::settled);
  for (std::size_t block : {2, 7, 16}) {
    SCOPED_TRACE(::testing::Message() << "blocks of " << block);
    dem::Simulation blocked = make(bed, block);
    // In pieces, as a run stops for its rows: a block never runs past the end of a call.
    blocked.advance(steps / 3, StepEnd::settled);
    blocked.advance(steps / 3, StepEnd::next_drifted);
    blocked.advance(steps - 2 * (steps / 3), StepEnd::settled);
    std::printf("[ measured ] blocks of %zu: %llu of %llu steps in %llu blocks, %llu list builds (plain: %llu)\n", block,
                static_cast<unsigned long long>(blocked.block_step_count()), static_cast<unsigned long long>(steps),
                static_cast<unsigned long long>(blocked.block_count()), static_cast<unsigned long long>(blocked.rebuild_count()),
                static_cast<unsigned long long>(plain.rebuild_count()));
    EXPECT_EQ(blocked.step_count(), steps);
    EXPECT_GT(blocked.block_step_count(), steps * 3 / 4);  // the blocks did run
    EXPECT_GE(plain.rebuild_count(), 3u);                  // and the lists were rebuilt between them
    EXPECT_EQ(blocked.rebuild_count(), plain.rebuild_count());
    EXPECT_EQ(differing_bits(state_of(blocked), state_of(plain)), 0u);
  }
}

TEST(TimeBlocks, EveryStepsWallLoadsOfABlockAreThoseOfItsPlainStep) {
  const Bed bed = strip(4, 30, 3, 0.05);
  dem::Simulation plain = make(bed, 1), blocked = make(bed, 8);
  blocked.advance(8, StepEnd::settled);
  for (int k = 0; k < 8; ++k) plain.step(k < 7 ? StepEnd::next_drifted : StepEnd::settled);
  const std::uint64_t blocks = blocked.block_count();
  blocked.advance(8, StepEnd::next_drifted);
  ASSERT_EQ(blocked.block_count(), blocks + 1);
  // The call's block (the look-ahead may make it shorter than 8, and a plain step follow).
  const auto loads = blocked.level_wall_loads();
  ASSERT_GE(loads.size(), 4u);
  for (std::size_t k = 0; k < loads.size(); ++k) {
    plain.step(StepEnd::next_drifted);
    for (std::size_t w = 0; w < 2; ++w) {
      EXPECT_EQ(std::memcmp(&loads[k][w].normal, &plain.wall_loads()[w].normal, sizeof(double)), 0) << "step " << k << ", wall " << w;
      EXPECT_EQ(loads[k][w].contacts, plain.wall_loads()[w].contacts);
      EXPECT_GT(loads[k][w].contacts, 0u);
    }
  }
}

TEST(TimeBlocks, ABlockTakenBackLeavesThePlainStepsPath) {
  // CompressionRun::advance takes a block back when a step inside it called for a row: after
  // undo_block, plain steps from the block's start give the plain run's bits. Both ends: a block
  // that ends drifted ahead keeps the undo's velocities and spins in the store's forces and
  // torques, one that ends settled (its last sums write those) in the kinematics copy (BlockUndo).
  const Bed bed = strip(4, 30, 3, 0.3);
  const std::uint64_t steps = 60;
  dem::Simulation plain = make(bed, 1);
  for (std::uint64_t k = 0; k < steps; ++k) plain.step(k + 1 < steps ? StepEnd::next_drifted : StepEnd::settled);
  for (const StepEnd end : {StepEnd::next_drifted, StepEnd::settled}) {
    SCOPED_TRACE(end == StepEnd::settled ? "a block that ends settled" : "a block that ends drifted ahead");
    dem::Simulation blocked = make(bed, 8);
    blocked.advance(20, StepEnd::settled);  // settled: the next block looks ahead from its forces
    dem::BlockUndo undo;
    const std::uint64_t before = blocked.step_count();
    // 3 steps, which this bed's look-ahead allows at once (8 it cuts to 3): the whole block, so
    // that it ends as asked.
    const std::uint64_t taken = blocked.advance_block(3, end, &undo);
    ASSERT_EQ(taken, 3u);
    ASSERT_TRUE(undo.valid);
    EXPECT_EQ(undo.motion_in_kinematics, end == StepEnd::settled);
    blocked.undo_block(undo);
    EXPECT_EQ(blocked.step_count(), before);
    EXPECT_THROW(blocked.undo_block(undo), std::logic_error);   // once only
    EXPECT_THROW(blocked.recompute_forces(), std::logic_error);  // the step is half done: only step()
    for (std::uint64_t k = before; k < steps; ++k) blocked.step(k + 1 < steps ? StepEnd::next_drifted : StepEnd::settled);
    EXPECT_EQ(differing_bits(state_of(blocked), state_of(plain)), 0u);
    blocked.forget_block_undo();
  }
}

TEST(TimeBlocks, AnUndoIsDeadAfterTheNextStep) {
  // Whatever follows a block (a step, a force evaluation, more steps or blocks) rewrites the
  // forces or the kinematics copy that hold the undo's velocities: undo_block then refuses
  // rather than restore them.
  const Bed bed = strip(4, 30, 3, 0.3);
  for (int next = 0; next < 4; ++next) {
    SCOPED_TRACE(::testing::Message() << "next action " << next);
    dem::Simulation blocked = make(bed, 8);
    blocked.advance(20, StepEnd::settled);
    dem::BlockUndo undo;
    ASSERT_EQ(blocked.advance_block(3, StepEnd::settled, &undo), 3u);
    ASSERT_TRUE(undo.valid);
    if (next == 0) blocked.step();
    if (next == 1) blocked.recompute_forces();
    if (next == 2) blocked.advance(4, StepEnd::settled);
    if (next == 3) blocked.advance_block(3, StepEnd::settled);  // another block, without an undo
    EXPECT_FALSE(undo.valid);
    EXPECT_THROW(blocked.undo_block(undo), std::logic_error);
    blocked.forget_block_undo();
  }
}

TEST(TimeBlocks, TheUndoTakesRoomForTheLastBlocksSpringsAtOnce) {
  // Once the undo was freed (before a list build, Simulation::release_step_scratch), the next
  // block takes room for the last block's count of springs and a sixteenth more at once, instead
  // of growing the buffers a slab at a time (each step up held the old buffer beside its copy).
  const Bed bed = strip(4, 30, 3, 0.3);
  dem::Simulation blocked = make(bed, 8);
  blocked.advance(20, StepEnd::settled);
  dem::BlockUndo undo;
  ASSERT_GE(blocked.advance_block(8, StepEnd::settled, &undo), 2u);
  const std::size_t springs = undo.springs.size();
  ASSERT_GT(springs, 100u);  // the strip's pebbles touch
  EXPECT_EQ(undo.springs_hint, springs);
  blocked.release_step_scratch();  // frees the undo's buffers, keeps the count
  EXPECT_EQ(undo.springs.capacity(), 0u);
  EXPECT_EQ(undo.springs_hint, springs);
  ASSERT_GE(blocked.advance_block(8, StepEnd::settled, &undo), 2u);
  const std::size_t room = springs + springs / 16;
  ASSERT_LE(undo.springs.size(), room);  // the bed's contacts barely change in 8 steps
  EXPECT_EQ(undo.springs.capacity(), room);
  blocked.forget_block_undo();
}

TEST(TimeBlocks, ALineOfSlabsABoxTooShortAndTwoThreadsGiveThePlainBits) {
  // The strip's long axis between walls: slabs along y without a ring.
  Bed bed = strip(4, 24, 3, 0.2);
  bed.domain.periodic = {true, false, false};
  dem::PlaneWall low, high;
  low.name = "y_low", low.normal = {0, 1, 0}, low.offset = 0;
  high.name = "y_high", high.normal = {0, -1, 0}, high.offset = -bed.domain.hi[1];
  bed.walls.push_back(low), bed.walls.push_back(high);
  dem::Simulation plain = make(bed, 1), blocked = make(bed, 8);
  for (int k = 0; k < 400; ++k) plain.step(k < 399 ? StepEnd::next_drifted : StepEnd::settled);
  blocked.advance(400, StepEnd::settled);
  EXPECT_GT(blocked.block_step_count(), 300u);
  EXPECT_EQ(differing_bits(state_of(blocked), state_of(plain)), 0u);

  // A box too short to cut into three slabs: plain steps, the same bits.
  const Bed tiny = strip(3, 3, 2, 0.2);
  dem::Simulation tiny_plain = make(tiny, 1), tiny_blocked = make(tiny, 8);
  for (int k = 0; k < 50; ++k) tiny_plain.step(k < 49 ? StepEnd::next_drifted : StepEnd::settled);
  tiny_blocked.advance(50, StepEnd::settled);
  EXPECT_EQ(tiny_blocked.block_step_count(), 0u);
  EXPECT_EQ(differing_bits(state_of(tiny_blocked), state_of(tiny_plain)), 0u);

  // Two threads: plain steps (blocks run on one), the same bits.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
  dem::Simulation two = make(bed, 8);
  two.advance(400, StepEnd::settled);
  omp_set_num_threads(threads);
  EXPECT_EQ(two.block_step_count(), 0u);
  EXPECT_EQ(differing_bits(state_of(two), state_of(plain)), 0u);
}

}  // namespace dem_time_blocks_test
}  // namespace
