// Crushing during loading (issue 4, beyond the paper): pebbles whose contact force passes their
// critical force (Eq. 7 with their own W) are softened or removed and the run goes on.
#include <gtest/gtest.h>

#include "scenario/compression.h"
#include "scenario/packing.h"
#include "small_bed.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace scenario_crushing_during_loading_test {

using namespace pebbledem;

namespace {
struct Rows : scenario::CompressionObserver {
  std::vector<scenario::CompressionSample> rows;
  void on_sample(const scenario::CompressionSample& s) override { rows.push_back(s); }
};

scenario::CompressionResult compress(scenario::RunConfig config, const dem::ParticleStore& packing, Rows& rows) {
  scenario::ProgressReporter quiet("test", true);
  auto setup = scenario::make_compression(config, packing);
  return scenario::run_compression(setup, config, rows, quiet);
}
}  // namespace

TEST(CrushingDuringLoading, WeakPebblesSoftenAndTheBedGivesWay) {
  auto config = scenes::small_bed_config(400);
  config.load.max_stress_Pa = 1e6;
  // Weak pebbles: W scale 0.5 uJ puts the critical force of a 90 GPa pebble pair near 1 N (its weak
  // tail below 0.5 N), at the top of the contact forces of a bed at 1 MPa (0.8 N): a few pebbles
  // crush. (At 1 uJ the weakest contact of this packing stays 1.35 x below its critical force.)
  config.strength.weibull_scale_J = 0.5e-6;
  scenario::ProgressReporter quiet("test", true);
  const auto packed = scenario::pack_bed(config, quiet);

  Rows intact_rows;
  const auto intact = compress(config, packed.particles, intact_rows);
  config.strength.during_loading = scenario::CrushResponse::soften;
  Rows soft_rows;
  const auto softened = compress(config, packed.particles, soft_rows);

  EXPECT_EQ(intact.crushed_pebbles, 0u);
  EXPECT_GT(softened.crushed_pebbles, 0u);
  // The crushed fraction only grows, and the bed with crushed (softened) pebbles strains more.
  double last = 0;
  for (const auto& r : soft_rows.rows) {
    EXPECT_GE(r.crushed_fraction, last);
    last = r.crushed_fraction;
  }
  EXPECT_GT(last, 0.0);
  EXPECT_GT(softened.strain_at_peak, intact.strain_at_peak);
}

}  // namespace scenario_crushing_during_loading_test
}  // namespace
