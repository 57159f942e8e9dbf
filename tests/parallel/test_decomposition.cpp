// parallel/decomposition.h: the grid follows the box (only non-periodic axes are split, the
// smallest interior face area wins) and the boundaries sit at pebble-count quantiles.
#include <gtest/gtest.h>

#include "common/error.h"
#include "parallel/decomposition.h"

using namespace pebbledem;

namespace {
dem::Domain oedometer() {
  dem::Domain d;
  d.lo = {-5e-3, -3.75e-3, 0}, d.hi = {5e-3, 3.75e-3, 11e-3};
  d.periodic = {false, true, false};
  return d;
}
}  // namespace

TEST(Decomposition, SplitsTheNonPeriodicAxisWithTheSmallestFaces) {
  const auto box = oedometer();
  // 10 x 7.5 x 11 mm: splitting z cuts 10 x 7.5 = 75 mm2 faces, splitting x 7.5 x 11 = 82.5.
  EXPECT_EQ(parallel::choose_grid(2, box, box.lo, box.hi, 0.6e-3), (std::array<int, 3>{1, 1, 2}));
  EXPECT_EQ(parallel::choose_grid(4, box, box.lo, box.hi, 0.6e-3), (std::array<int, 3>{2, 1, 2}));
  EXPECT_EQ(parallel::choose_grid(1, box, box.lo, box.hi, 0.6e-3), (std::array<int, 3>{1, 1, 1}));
  // The periodic y axis is never split, and sub-domains narrower than the halo are refused.
  for (int ranks : {2, 3, 6, 8})
    EXPECT_EQ(parallel::choose_grid(ranks, box, box.lo, box.hi, 0.6e-3)[1], 1);
  EXPECT_THROW(parallel::choose_grid(256, box, box.lo, box.hi, 1e-3), InputError);  // at most 10 x 11 of 1 mm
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
}
