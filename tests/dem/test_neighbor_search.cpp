// dem/neighbor_search: the folded cell grid along a periodic axis (what a rank of a run split
// along that axis holds: its slab near one face, the raw copies and images near the other) finds
// exactly the pairs a brute-force scan over all entries finds, with a grid a fraction of the
// period long; a bed that fills the period is never folded. Tolerance: none (sets of pairs).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>

#include "dem/neighbor_search.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace dem_neighbor_search_test {

using namespace pebbledem;

namespace {

constexpr double kRadius = 0.25, kSkin = 0.05;

dem::Domain long_periodic_box() {
  dem::Domain d;
  d.lo = {0, 0, 0}, d.hi = {4, 40, 4};
  d.periodic = {false, true, false};
  return d;
}

// `count` pebbles at random in x, z and in the given y bands.
dem::ParticleStore pebbles_in_bands(const std::vector<std::pair<double, double>>& bands, std::size_t count, std::uint64_t seed) {
  stats::RandomStream random(seed, 1);
  dem::ParticleStore s;
  for (std::size_t k = 0; k < count; ++k) {
    const auto& band = bands[k % bands.size()];
    s.add({random.uniform(0.3, 3.7), random.uniform(band.first, band.second), random.uniform(0.3, 3.7)}, kRadius, 1.0, 1.0, 0.0);
  }
  return s;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> listed_pairs(const dem::ParticleStore& s, const dem::PairContacts& pairs) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  // By ids, lower first (the list holds each pair lower along y first: dem/pair_orientation.h).
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::uint32_t a = s.id[pairs.first[k]], b = s.id[pairs.second[k]];
    out.insert({std::min(a, b), std::max(a, b)});
  }
  return out;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const dem::ParticleStore& s) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = 0; j < s.size(); ++j) {
      if (s.id[j] <= s.id[i]) continue;
      const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j];
      const double reach = s.radius[i] + s.radius[j] + kSkin;
      if (dx * dx + dy * dy + dz * dz < reach * reach) out.insert({s.id[i], s.id[j]});
    }
  return out;
}

}  // namespace

TEST(NeighborSearch, AFoldedGridAlongAPeriodicAxisFindsEveryPair) {
  // A slab at the low face, [-0.6, 6) (images below the face included), and a band at the high
  // face, [39.4, 40.6): raw copies from across the wrap and images of the slab's pebbles there.
  const auto box = long_periodic_box();
  const auto s = pebbles_in_bands({{-0.6, 6.0}, {39.4, 40.6}}, 1500, 7);
  dem::NeighborSearch search;
  dem::PairContacts pairs;
  dem::WallContacts walls;
  search.build(s, box, {}, dem::listed_along_now(s, box), {}, kSkin, false, {}, pairs, walls);
  const auto expected = brute_force_pairs(s);
  EXPECT_EQ(listed_pairs(s, pairs), expected);
  EXPECT_EQ(pairs.size(), expected.size()) << "a pair listed twice";
  // Unfolded the grid would span 41.2 / 0.55 = 75 cells along y; folded, the high band sits on
  // the slab: 6.6 / 0.55 = 13.
  EXPECT_LE(search.grid_cells()[1], 14);
  std::printf("[ measured ] %zu pairs, grid %d x %d x %d cells (75 along y unfolded)\n", pairs.size(), search.grid_cells()[0],
              search.grid_cells()[1], search.grid_cells()[2]);
}

TEST(NeighborSearch, ABedThatFillsThePeriodIsNotFolded) {
  const auto box = long_periodic_box();
  const auto s = pebbles_in_bands({{0.0, 40.0}}, 3000, 11);
  dem::NeighborSearch search;
  dem::PairContacts pairs;
  dem::WallContacts walls;
  search.build(s, box, {}, dem::listed_along_now(s, box), {}, kSkin, false, {}, pairs, walls);
  EXPECT_EQ(listed_pairs(s, pairs), brute_force_pairs(s));
  EXPECT_GE(search.grid_cells()[1], 70);
}

}  // namespace dem_neighbor_search_test
}  // namespace
