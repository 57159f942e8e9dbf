// The engine's results do not depend on the order of the pebbles in memory (the property a split
// between MPI ranks needs, tested here without MPI): the same bed fed in another order, and run
// with spatial re-sorts at other rebuilds, gives the same bits for every pebble after 1,000 steps
// of a stirred bed with periodic pairs, friction and moving walls. Before the pair orientation and
// the per-pebble sums were made canonical (lower id first across periodic faces, sums in partner-id
// order) both runs differed after a few steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <map>
#include <numeric>
#include <random>

#include "../mpi/decomposed_bed.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace parallel_canonical_order_test {

using namespace pebbledem;

namespace {

std::map<std::uint32_t, std::array<double, 9>> by_id(const dem::ParticleStore& s) {
  std::map<std::uint32_t, std::array<double, 9>> out;
  for (std::size_t i = 0; i < s.size(); ++i) out[s.id[i]] = {s.x[i], s.y[i], s.z[i], s.vx[i], s.vy[i], s.vz[i], s.fx[i], s.fy[i], s.fz[i]};
  return out;
}

}  // namespace

TEST(CanonicalOrder, InputOrderAndResortScheduleLeaveEveryBit) {
  auto reference = mpitest::stirred_bed(4.0);
  // The same pebbles (same ids) in a shuffled order, and re-sorted at every rebuild.
  auto shuffled = mpitest::stirred_bed(4.0);
  {
    // The pebbles as the reference holds them after its first force evaluation, in a shuffled
    // order with their forces cleared, in a Simulation that re-sorts at every rebuild: its own
    // first evaluation gives the reference's forces (the springs start from zero in both).
    dem::ParticleStore initial = reference.simulation.particles();
    initial.clear_ghosts();
    std::vector<std::uint32_t> order(initial.size());
    std::iota(order.begin(), order.end(), 0u);
    std::shuffle(order.begin(), order.end(), std::mt19937(11));
    initial.permute(order);
    for (auto* f : {&initial.fx, &initial.fy, &initial.fz, &initial.tx, &initial.ty, &initial.tz}) std::fill(f->begin(), f->end(), 0.0);
    auto settings = reference.simulation.settings();
    settings.sort_every_rebuilds = 1;
    auto walls = reference.simulation.walls();
    for (auto& w : walls) w.velocity = 0;  // as the reference's were at its construction
    shuffled.simulation = dem::Simulation(std::move(initial), reference.simulation.domain(), walls, settings);
    shuffled.simulation.walls() = reference.simulation.walls();
  }
  for (int k = 0; k < 1000; ++k) reference.simulation.step(), shuffled.simulation.step();
  const auto a = by_id(reference.simulation.particles()), b = by_id(shuffled.simulation.particles());
  ASSERT_EQ(a.size(), b.size());
  std::size_t differ = 0;
  for (const auto& [id, values] : a)
    for (std::size_t c = 0; c < values.size(); ++c) differ += std::bit_cast<std::uint64_t>(values[c]) != std::bit_cast<std::uint64_t>(b.at(id)[c]);
  EXPECT_EQ(differ, 0u);
  const auto& la = reference.simulation.wall_loads();
  const auto& lb = shuffled.simulation.wall_loads();
  for (std::size_t w = 0; w < la.size(); ++w) EXPECT_EQ(std::bit_cast<std::uint64_t>(la[w].normal), std::bit_cast<std::uint64_t>(lb[w].normal));
  std::printf("[ measured ] %llu and %llu rebuilds, all positions, velocities and forces equal\n",
              static_cast<unsigned long long>(reference.simulation.rebuild_count()),
              static_cast<unsigned long long>(shuffled.simulation.rebuild_count()));
}


// The spatial sort's order (memory layout only; the test above shows it changes no result): a
// Morton key interleaves x, y and z bits, so that each axis step moves the key forward and cells
// that share a 2^k block share the key's high bits.
TEST(CanonicalOrder, MortonKeyInterleavesCellBits) {
  using pebbledem::dem::morton_key;
  EXPECT_EQ(morton_key(1, 0, 0), 1u);
  EXPECT_EQ(morton_key(0, 1, 0), 2u);
  EXPECT_EQ(morton_key(0, 0, 1), 4u);
  EXPECT_EQ(morton_key(3, 0, 0), 9u);   // x bits 0 and 1 at key bits 0 and 3
  EXPECT_EQ(morton_key(0, 5, 0), 130u);  // y bits 0 and 2 at key bits 1 and 7
  EXPECT_EQ(morton_key(0x1fffff, 0x1fffff, 0x1fffff), (std::uint64_t{1} << 63) - 1);
  EXPECT_EQ(morton_key(std::uint64_t{1} << 21, 0, 0), 0u);  // only the low 21 bits count
  for (std::uint64_t c = 0; c < 300; c += 7) {
    EXPECT_LT(morton_key(c, 11, 13), morton_key(c + 1, 11, 13));
    EXPECT_LT(morton_key(11, c, 13), morton_key(11, c + 1, 13));
    EXPECT_LT(morton_key(11, 13, c), morton_key(11, 13, c + 1));
  }
  // The 8 cells of a 2x2x2 block aligned at even indices are 8 consecutive keys.
  EXPECT_EQ(morton_key(5, 3, 7) - morton_key(4, 2, 6), 7u);
}

}  // namespace parallel_canonical_order_test
}  // namespace
