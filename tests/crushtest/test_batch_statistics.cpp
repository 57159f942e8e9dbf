// Batch statistics: which pebbles count, and the distributions.
#include <gtest/gtest.h>

#include "crushtest/batch_statistics.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace crushtest_batch_statistics_test {

using namespace pebbledem::crushtest;

namespace {
PebbleFit pebble(double kappa, double W, double F, std::vector<std::string> flags = {}) {
  PebbleFit p;
  p.kappa = kappa;
  p.E_pebble_Pa = kappa * 90e9;
  p.strain_energy_J = W;
  p.crush_force_N = F;
  p.bed_critical_force_N = 2 * F;
  p.flags = std::move(flags);
  return p;
}
}  // namespace

TEST(BatchStatistics, FlaggedPebblesOnlyLeftOutWhenAsked) {
  std::vector<PebbleFit> fitted{pebble(0.5, 1e-5, 5), pebble(0.6, 2e-5, 6), pebble(1.2, 3e-5, 7, {"kappa_above_1"}),
                                pebble(INFINITY, 4e-5, 8, {"stiffer_than_anvil"}), pebble(0.4, 1.5e-5, 5.5)};
  const BatchStatistics all = batch_statistics(fitted, false, 4);
  EXPECT_EQ(all.included.size(), 4u);  // the infinite kappa always goes
  ASSERT_EQ(all.left_out.size(), 1u);
  EXPECT_EQ(all.left_out[0], 3u);
  EXPECT_EQ(all.kappa.n, 4u);
  EXPECT_NEAR(all.kappa.mean, (0.5 + 0.6 + 1.2 + 0.4) / 4, 1e-15);  // kappa above 1 counts, unclipped
  EXPECT_NEAR(all.kappa.max, 1.2, 1e-15);
  ASSERT_TRUE(all.kappa.weibull);
  EXPECT_EQ(all.kappa.classes.size(), 4u);
  EXPECT_EQ(all.E_GPa.classes.size(), 0u);
  EXPECT_EQ(all.strain_energy_J.classes.size(), 4u);

  const BatchStatistics clean = batch_statistics(fitted, true, 4);
  EXPECT_EQ(clean.included.size(), 3u);
  EXPECT_EQ(clean.left_out.size(), 2u);
  EXPECT_NEAR(clean.kappa.mean, 0.5, 1e-15);
}

TEST(BatchStatistics, TooFewForAWeibullFitSaysWhy) {
  const BatchStatistics one = batch_statistics({pebble(0.5, 1e-5, 5)}, false, 10);
  EXPECT_EQ(one.kappa.n, 1u);
  EXPECT_FALSE(one.kappa.weibull);
  EXPECT_EQ(one.kappa.note, "no Weibull fit: Weibull fit needs at least two values");
}

}  // namespace crushtest_batch_statistics_test
}  // namespace
