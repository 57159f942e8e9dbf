// parallel/decomposition.h: the grid follows the box (the smallest face area between sub-domains
// wins, the wrap of a split periodic axis counted as a face) and the boundaries sit at pebble-count
// quantiles.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/error.h"
#include "parallel/decomposition.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace parallel_decomposition_test {

using namespace pebbledem;

namespace {
dem::Domain oedometer() {
  dem::Domain d;
  d.lo = {-5e-3, -3.75e-3, 0}, d.hi = {5e-3, 3.75e-3, 11e-3};
  d.periodic = {false, true, false};
  return d;
}
}  // namespace

TEST(Decomposition, SplitsTheAxisWithTheSmallestFaces) {
  const auto box = oedometer();
  // 10 x 7.5 x 11 mm: splitting z cuts 10 x 7.5 = 75 mm2 faces, splitting x 7.5 x 11 = 82.5, and
  // splitting the periodic y in two makes two faces (the cut and the wrap) of 10 x 11 = 220.
  EXPECT_EQ(parallel::choose_grid(2, box, box.lo, box.hi, 0.6e-3), (std::array<int, 3>{1, 1, 2}));
  EXPECT_EQ(parallel::choose_grid(4, box, box.lo, box.hi, 0.6e-3), (std::array<int, 3>{2, 1, 2}));
  EXPECT_EQ(parallel::choose_grid(1, box, box.lo, box.hi, 0.6e-3), (std::array<int, 3>{1, 1, 1}));
  // Sub-domains narrower than the halo are refused.
  EXPECT_THROW(parallel::choose_grid(1024, box, box.lo, box.hi, 1e-3), InputError);  // at most 10 x 7 x 11 of 1 mm
  // 12 ranks of at least 2.5 mm (at most 4 x 3 x 4): a grid that fits.
  const auto twelve = parallel::choose_grid(12, box, box.lo, box.hi, 2.5e-3);
  EXPECT_EQ(twelve[0] * twelve[1] * twelve[2], 12);
}

TEST(Decomposition, APeriodicAxisMuchLongerThanTheOthersIsSplit) {
  // The paper's bed widened 5 x 25 times: 10 R x 150 R periodic x 45 R (R = 1): along y the two
  // faces of 10 x 45 (900) beat one face of 150 x 45 along x (6,750) and one of 10 x 150 along z.
  dem::Domain box;
  box.lo = {0, 0, 0}, box.hi = {10, 150, 45};
  box.periodic = {false, true, false};
  EXPECT_EQ(parallel::choose_grid(2, box, box.lo, box.hi, 2.2), (std::array<int, 3>{1, 2, 1}));
  // 8 ranks: 1 x 4 x 2 (4 x 450 + 1,500 = 3,300) beats 1 x 8 x 1 (8 x 450 = 3,600).
  EXPECT_EQ(parallel::choose_grid(8, box, box.lo, box.hi, 2.2), (std::array<int, 3>{1, 4, 2}));
  // Not when the configuration keeps periodic axes whole.
  parallel::GridRequest whole_periodic;
  whole_periodic.split_periodic = false;
  EXPECT_EQ(parallel::choose_grid(2, box, box.lo, box.hi, 2.2, whole_periodic), (std::array<int, 3>{1, 1, 2}));
}

TEST(Decomposition, ARequestedGridIsTakenOrRefusedByName) {
  const auto box = oedometer();
  parallel::GridRequest request;
  request.grid = {1, 2, 1};
  EXPECT_EQ(parallel::choose_grid(2, box, box.lo, box.hi, 0.6e-3, request), (std::array<int, 3>{1, 2, 1}));
  request.grid = {0, 2, 0};  // y given, the rest chosen: 2 x 2 x 2 beats 1 x 2 x 4 and 4 x 2 x 1
  EXPECT_EQ(parallel::choose_grid(8, box, box.lo, box.hi, 0.6e-3, request), (std::array<int, 3>{2, 2, 2}));
  request.grid = {1, 2, 2};
  try {
    parallel::choose_grid(2, box, box.lo, box.hi, 0.6e-3, request);
    FAIL() << "a 4-domain grid for 2 ranks was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grid_x x grid_y x grid_z"), std::string::npos) << e.what();
  }
  request.grid = {0, 16, 0};  // 7.5 mm / 16 < 0.6 mm
  EXPECT_THROW(parallel::choose_grid(16, box, box.lo, box.hi, 0.6e-3, request), InputError);
}

TEST(Decomposition, APeriodicAxisWrapsAndEndsAtTheBoxFaces) {
  parallel::Decomposition d;
  d.grid = {1, 3, 2};
  d.periodic = {false, true, false};
  d.box_lo = {-1, -3, 0}, d.box_hi = {1, 3, 5};
  d.cuts[1] = {-1.0, 1.0};
  d.cuts[2] = {2.0};
  // Along y the end sub-domains are neighbours across the wrap and stop at the faces.
  EXPECT_EQ(d.neighbour(0, 1, -1), 2);
  EXPECT_EQ(d.neighbour(2, 1, +1), 0);
  EXPECT_EQ(d.neighbour(1, 1, +1), 2);
  EXPECT_EQ(d.lower(0, 1), -3.0);
  EXPECT_EQ(d.upper(2, 1), 3.0);
  // Along the non-periodic z they still reach to infinity, without a neighbour beyond.
  EXPECT_EQ(d.neighbour(0, 2, -1), -1);
  EXPECT_EQ(d.neighbour(3, 2, +1), -1);
  EXPECT_TRUE(std::isinf(d.upper(3, 2)));
  // A grid of one along an axis has no neighbour there, periodic or not.
  parallel::Decomposition single = d;
  single.grid = {1, 1, 2};
  EXPECT_EQ(single.neighbour(0, 1, +1), -1);
}

TEST(Decomposition, OwnersAndNeighboursFollowTheCuts) {
  parallel::Decomposition d;
  d.grid = {2, 1, 3};
  d.cuts[0] = {0.0};
  d.cuts[2] = {1.0, 2.0};
  EXPECT_EQ(d.owner_of(-1, 0, 0.5), 0);
  EXPECT_EQ(d.owner_of(1, 0, 0.5), 1);
  EXPECT_EQ(d.owner_of(-1, 0, 1.0), 2);  // a cut belongs to the upper sub-domain
  EXPECT_EQ(d.owner_of(5, 9, 99), 5);    // the outer sub-domains reach to infinity
  EXPECT_EQ(d.neighbour(0, 0, +1), 1);
  EXPECT_EQ(d.neighbour(0, 0, -1), -1);
  EXPECT_EQ(d.neighbour(2, 2, +1), 4);
  EXPECT_EQ(d.lower(2, 2), 1.0);
  EXPECT_EQ(d.upper(2, 2), 2.0);
}

TEST(Decomposition, CutsAtQuantilesKeepTheHaloWidth) {
  parallel::AxisHistogram h;
  h.lo = 0, h.hi = 10;
  h.counts.assign(1000, 0.0);
  for (int k = 0; k < 3000; ++k) h.add(k < 2000 ? 1.0 + k * 1e-3 : 5.0 + (k - 2000) * 1e-3);  // 2000 in [1,3), 1000 in [5,6)
  const auto two = parallel::quantile_cuts(h, 2, 0.1);
  ASSERT_EQ(two.size(), 1u);
  EXPECT_NEAR(two[0], 2.5, 0.02);  // 1500 below
  const auto three = parallel::quantile_cuts(h, 3, 0.1);
  EXPECT_NEAR(three[0], 2.0, 0.02);
  EXPECT_NEAR(three[1], 3.0, 0.02);
  // Crowded cuts are pulled apart to the minimum width.
  const auto wide = parallel::quantile_cuts(h, 3, 2.0);
  EXPECT_GE(wide[1] - wide[0], 2.0 - 1e-12);
  // A periodic axis's end sub-domains end at the bounds: they keep the width too. The first
  // quantile, 2.0, is pushed to 0 + 2.5; the second, 3.0, to 2.5 + 2.5.
  const auto closed = parallel::quantile_cuts(h, 3, 2.5, true);
  EXPECT_NEAR(closed[0], 2.5, 1e-12);
  EXPECT_NEAR(closed[1], 5.0, 1e-12);
  EXPECT_GE(10.0 - closed[1], 2.5 - 1e-12);
}

}  // namespace parallel_decomposition_test
}  // namespace
