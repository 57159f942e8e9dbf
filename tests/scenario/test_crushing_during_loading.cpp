// Crushing during loading (issue 4, beyond the paper): pebbles whose contact force passes their
// critical force (Eq. 7 with their own W) are softened or removed and the run goes on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "common/error.h"
#include "dem/simulation_state.h"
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

// A serial run's guards keep their last good state without the pebbles' constants, taken from the
// bed when it is handed on (scenario/compression.cpp). A crush softens pebbles after that state
// was kept: it must still hold the moduli of its own time, those of pebbles crushed since
// unsoftened. The state comes from a guard that the test trips right after the first crush.
TEST(CrushingDuringLoading, TheLastGoodStateKeepsTheModuliItWasTakenWith) {
  auto config = scenes::small_bed_config(400);
  config.load.max_stress_Pa = 1e6;
  config.strength.weibull_scale_J = 0.5e-6;  // as above: a few pebbles crush
  config.strength.during_loading = scenario::CrushResponse::soften;
  scenario::ProgressReporter quiet("test", true);
  const auto packed = scenario::pack_bed(config, quiet);
  std::vector<double> E_by_id;
  for (std::size_t k = 0; k < packed.particles.size(); ++k) {
    E_by_id.resize(std::max<std::size_t>(E_by_id.size(), packed.particles.id[k] + 1));
    E_by_id[packed.particles.id[k]] = packed.particles.youngs_modulus[k];
  }
  auto setup = scenario::make_compression(config, packed.particles);
  Rows rows;
  scenario::CompressionRun run(setup, config, rows, quiet);
  dem::SimulationState good;
  scenario::CompressionState good_programme;
  bool handed_on = false;
  run.on_guard_failure = [&](const dem::SimulationState& s, const scenario::CompressionState& p) {
    good = s, good_programme = p, handed_on = true;
  };
  run.keep_good_states();
  while (!run.finished() && run.state().crushed_count == 0) run.advance(1);
  ASSERT_GT(run.state().crushed_count, 0u) << "nothing crushed: the scene does not test it";
  run.simulation().particles().vx[0] = 1e3;  // [m/s]: the energy guard stops the run at its next check
  EXPECT_THROW(
      {
        while (!run.finished()) run.advance(1);
      },
      SimulationError);
  ASSERT_TRUE(handed_on);
  ASSERT_TRUE(good.particles.has_constants());
  const auto& now = run.state().crushed_by_id;
  std::size_t crushed_then = 0, crushed_since = 0;
  for (std::size_t k = 0; k < good.particles.size(); ++k) {
    const std::uint32_t id = good.particles.id[k];
    const bool then = id < good_programme.crushed_by_id.size() && good_programme.crushed_by_id[id];
    crushed_then += then;
    crushed_since += !then && id < now.size() && now[id];
    EXPECT_EQ(good.particles.youngs_modulus[k], then ? config.strength.softened_modulus_Pa : E_by_id[id]) << "pebble " << id;
  }
  std::printf("[ measured ] pebbles crushed before the last good state %zu, after it %zu\n", crushed_then, crushed_since);
  EXPECT_GT(crushed_since, 0u) << "no pebble crushed after the last good state: the scene does not test it";
}

}  // namespace scenario_crushing_during_loading_test
}  // namespace
