// dem/pair_orientation.h and the list the neighbour search builds with it: each pair is listed
// exactly once, from its lower pebble along the orientation axis (or, across a periodic face of
// that axis, from the pebble whose partner's image lies above it), so every pair points up the
// axis, as time blocks need (dem/time_blocks.h). Tolerance: none (decisions and sets of pairs).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <utility>

#include "dem/neighbor_search.h"
#include "dem/pair_orientation.h"
#include "dem/periodic_images.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace dem_pair_orientation_test {

using namespace pebbledem;

TEST(PairOrientation, TheAxisIsTheLongestAndTheFirstOfEqualOnes) {
  dem::Domain d;
  d.hi = {4, 40, 4};
  EXPECT_EQ(dem::orientation_axis(d), 1);
  d.hi = {4, 4, 40};
  EXPECT_EQ(dem::orientation_axis(d), 2);
  d.hi = {8, 8, 4};
  EXPECT_EQ(dem::orientation_axis(d), 0);
  d.lo = {0, -1, 0}, d.hi = {8, 8, 4};
  EXPECT_EQ(dem::orientation_axis(d), 1);
}

TEST(PairOrientation, ExactlyOneOfThePairsTwoScansListsIt) {
  // The scan from p sees q (an image `k` periods along the axis away, or raw), the scan from q
  // sees p (then the image -k away). Ties of coordinate, images across the axis's faces, both
  // signs: always one of the two, never a pebble with its own image.
  stats::RandomStream random(5, 1);
  const double coordinates[] = {0.0, 1e-300, 0.1, 0.1 + 1e-17, 0.3, -0.2};
  int checked = 0;
  for (std::uint32_t id_p : {0u, 7u, 1000u})
    for (std::uint32_t id_q : {0u, 3u, 7u, 4000u})
      for (double cp : coordinates)
        for (double cq : coordinates)
          for (int image : {-1, 0, 1, 2}) {
            const bool from_p = dem::listed_from(id_p, cp, id_q, cq, image);
            const bool from_q = dem::listed_from(id_q, cq, id_p, cp, -image);
            if (id_p == id_q) {
              EXPECT_FALSE(from_p || from_q) << "a pebble paired with its own image";
              continue;
            }
            EXPECT_NE(from_p, from_q) << id_p << " at " << cp << ", " << id_q << " at " << cq << ", image " << image;
            if (image == 0 && cp != cq) {
              EXPECT_EQ(from_p, cp < cq) << "not from the lower pebble";
            }
            if (image != 0) {
              EXPECT_EQ(from_p, image > 0) << "not from the pebble the image lies above";
            }
            ++checked;
          }
  EXPECT_GT(checked, 300);
}

// A box periodic in x and y, longest along y, with pebbles at random, a fifth of them at the very
// y of another (ties), and images across both periodic axes.
struct Scene {
  dem::Domain domain;
  dem::ParticleStore store;
  std::vector<dem::ImageOffset> offsets;
};

constexpr double kRadius = 0.25, kSkin = 0.05;

Scene scene(std::size_t count) {
  Scene s;
  s.domain.lo = {0, 0, 0}, s.domain.hi = {4, 12, 4};
  s.domain.periodic = {true, true, false};
  stats::RandomStream random(23, 1);
  for (std::size_t k = 0; k < count; ++k) {
    dem::Vec3 at{random.uniform(0.0, 4.0), random.uniform(0.0, 12.0), random.uniform(0.3, 3.7)};
    if (k % 5 == 4) {  // at the y of an earlier pebble, within reach of it
      const auto other = static_cast<std::size_t>(random.uniform(0.0, static_cast<double>(k - 1)));
      at = {std::clamp(s.store.x[other] + random.uniform(-0.3, 0.3), 0.0, 3.999), s.store.y[other],
            std::clamp(s.store.z[other] + random.uniform(-0.3, 0.3), 0.3, 3.7)};
    }
    s.store.add(at, kRadius, 1.0, 1.0, 0.0);
  }
  s.offsets = dem::build_periodic_ghosts(s.store, s.domain, 2 * kRadius + kSkin);
  return s;
}

TEST(PairOrientation, TheListHoldsEveryPairOncePointingUpTheAxis) {
  Scene sc = scene(1200);
  const auto& s = sc.store;
  dem::NeighborSearch search;
  dem::PairContacts pairs;
  dem::WallContacts walls;
  search.build(s, sc.domain, sc.offsets, dem::listed_along_now(s, sc.domain), {}, kSkin, false, {}, pairs, walls);
  // The reference: every pair of pebbles (by ids) within reach at their nearest images.
  std::set<std::pair<std::uint32_t, std::uint32_t>> expected;
  const auto nearest = [](double d, double length) { return d - length * std::round(d / length); };
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const double dx = nearest(s.x[i] - s.x[j], 4.0), dy = nearest(s.y[i] - s.y[j], 12.0), dz = s.z[i] - s.z[j];
      const double reach = 2 * kRadius + kSkin;
      if (dx * dx + dy * dy + dz * dz < reach * reach) expected.insert({std::min(s.id[i], s.id[j]), std::max(s.id[i], s.id[j])});
    }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> listed;
  std::size_t ties = 0, across = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::uint32_t f = pairs.first[k], g = pairs.second[k];
    ASSERT_LT(f, s.size()) << "a first that is not a raw pebble";
    const std::uint32_t a = s.id[f], b = s.pebble_id(g);
    ++listed[{std::min(a, b), std::max(a, b)}];
    const int image = g < s.size() ? 0 : sc.offsets[g - s.size()][1];
    if (image != 0) {
      EXPECT_GT(image, 0) << "pair " << a << "-" << b << " listed from the pebble its partner's image lies below";
      EXPECT_GT(s.y[g], s.y[f]);
      ++across;
    } else if (s.y[f] == s.y[g]) {
      EXPECT_LT(a, b) << "a tie listed from the higher id";
      ++ties;
    } else {
      EXPECT_LT(s.y[f], s.y[g]) << "pair " << a << "-" << b << " points down the axis";
    }
  }
  for (const auto& [key, times] : listed) EXPECT_EQ(times, 1) << "pair " << key.first << "-" << key.second << " listed twice";
  std::set<std::pair<std::uint32_t, std::uint32_t>> got;
  for (const auto& [key, times] : listed) got.insert(key);
  EXPECT_EQ(got, expected);
  EXPECT_GT(ties, 10u) << "the scene lost its ties";
  EXPECT_GT(across, 10u) << "the scene lost its pairs across the y faces";
  std::printf("[ measured ] %zu pairs, %zu ties of y, %zu across the y faces\n", pairs.size(), ties, across);
}

}  // namespace dem_pair_orientation_test
}  // namespace
