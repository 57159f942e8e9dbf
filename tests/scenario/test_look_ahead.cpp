// The look-ahead (dem::Simulation::step with StepEnd::next_drifted; CompressionRun::step): the
// next step's first half kick and drift done with this step's sums. A loading cycle of a small
// bed, with crushing (softened pebbles, so list rebuilds forced mid-run), the contact-network
// check changing the time step, and rows taken on stress and travel quanta, gives the same rows,
// peak and final pebbles to the bit with and without it. A look-ahead that used the wrong forces,
// the wrong step length, a stale rebuild reference or took a row half a step on breaks this at
// the first differing bit, which the loading cycle then grows.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "scenario/compression.h"
#include "scenario/packing.h"
#include "cycle_values.h"
#include "small_bed.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace scenario_look_ahead_test {

using namespace pebbledem;
using StepEnd = dem::Simulation::StepEnd;

namespace {

struct Outcome {
  scenes::CycleValues values;
  std::uint64_t steps = 0, drifted = 0, timestep_changes = 0;
  std::size_t crushed = 0, rows = 0;
};

Outcome compress(const scenario::RunConfig& config, const dem::ParticleStore& packing, StepEnd end) {
  scenario::ProgressReporter quiet("test", true);
  auto setup = scenario::make_compression(config, packing);
  Outcome out;
  scenario::CompressionRun run(setup, config, out.values, quiet);
  while (!run.finished()) {
    run.step(end);
    out.drifted += setup.simulation.drifted_ahead();
  }
  const auto result = run.finish();
  out.steps = result.steps, out.crushed = result.crushed_pebbles, out.rows = result.samples;
  out.timestep_changes = result.timestep_changes;
  out.values.add_pebbles(setup.simulation.particles());
  return out;
}
}  // namespace

TEST(LookAhead, ALoadingCycleGivesTheSameBitsWithAndWithout) {
  auto config = scenes::small_bed_config(300);
  config.bed.half_width_x_m = 5 * config.bed.radius_m, config.bed.half_width_y_m = 4 * config.bed.radius_m;
  config.load.max_stress_Pa = 1e6;
  config.strength.weibull_scale_J = 0.5e-6;  // weak pebbles: some crush (test_crushing_during_loading.cpp)
  config.strength.during_loading = scenario::CrushResponse::soften;
  config.time.stability_check_steps = 200;
  scenario::ProgressReporter quiet("test", true);
  const auto packed = scenario::pack_bed(config, quiet);

  const Outcome settled = compress(config, packed.particles, StepEnd::settled);
  const Outcome ahead = compress(config, packed.particles, StepEnd::next_drifted);
  std::printf("[ measured ] %llu steps, %llu drifted ahead, %zu rows, %zu crushed, %llu time-step changes\n",
              static_cast<unsigned long long>(ahead.steps), static_cast<unsigned long long>(ahead.drifted), ahead.rows,
              ahead.crushed, static_cast<unsigned long long>(ahead.timestep_changes));
  EXPECT_EQ(settled.drifted, 0u);
  // The look-ahead took most steps (not those before rows, guards, checks: ~4 % of them)...
  EXPECT_GT(ahead.drifted, ahead.steps * 9 / 10);
  // ... and the run covers what it must cope with.
  EXPECT_GT(ahead.crushed, 0u);
  EXPECT_GT(ahead.timestep_changes, 0u);
  EXPECT_GT(ahead.rows, 50u);
  EXPECT_EQ(ahead.steps, settled.steps);
  EXPECT_EQ(ahead.rows, settled.rows);
  ASSERT_EQ(ahead.values.v.size(), settled.values.v.size());
  const std::size_t differing = scenes::differing_bits(ahead.values.v, settled.values.v);
  EXPECT_EQ(differing, 0u) << differing << " of " << ahead.values.v.size() << " values differ";
}

}  // namespace scenario_look_ahead_test
}  // namespace
