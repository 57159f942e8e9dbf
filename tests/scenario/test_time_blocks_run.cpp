// The loading programme over time blocks (CompressionRun::advance, dem/time_blocks.h): a loading
// cycle of a small bed gives the same rows, peak and final pebbles to the bit in blocks as in
// plain steps, with crushing (softened pebbles: list rebuilds forced mid-run), the contact-network
// check changing the time step, and rows on stress and travel quanta, some of which fall inside a
// block and make it be taken back. A block whose steps' stresses were read wrongly, a row taken a
// step late, or an undo that left anything of the block behind breaks this at the first bit.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "scenario/compression.h"
#include "scenario/packing.h"
#include "cycle_values.h"
#include "small_bed.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace scenario_time_blocks_run_test {

using namespace pebbledem;
using StepEnd = dem::Simulation::StepEnd;


struct Outcome {
  scenes::CycleValues values;
  std::uint64_t steps = 0, block_steps = 0, taken_back = 0, timestep_changes = 0;
  std::size_t crushed = 0, rows = 0;
};

Outcome compress(scenario::RunConfig config, const dem::ParticleStore& packing, std::size_t time_blocks) {
  config.parallel.time_blocks = time_blocks;
  scenario::ProgressReporter quiet("test", true);
  auto setup = scenario::make_compression(config, packing);
  Outcome out;
  scenario::CompressionRun run(setup, config, out.values, quiet);
  if (time_blocks == 1)
    while (!run.finished()) run.step(StepEnd::next_drifted);
  else
    while (!run.finished()) run.advance(UINT64_MAX, StepEnd::next_drifted);
  const auto result = run.finish();
  out.steps = result.steps, out.crushed = result.crushed_pebbles, out.rows = result.samples;
  out.timestep_changes = result.timestep_changes;
  out.block_steps = setup.simulation.block_step_count(), out.taken_back = run.blocks_taken_back();
  out.values.v.push_back(result.peak_stress_Pa), out.values.v.push_back(result.residual_strain);
  out.values.add_pebbles(setup.simulation.particles());
  return out;
}

TEST(TimeBlocksRun, ALoadingCycleGivesThePlainStepsBits) {
  auto config = scenes::small_bed_config(300);
  // Long in y, so that the bed makes ten slabs.
  config.bed.half_width_x_m = 3 * config.bed.radius_m, config.bed.half_width_y_m = 11 * config.bed.radius_m;
  config.load.max_stress_Pa = 0.7e6;
  config.strength.weibull_scale_J = 0.5e-6;  // weak pebbles: some crush (test_crushing_during_loading.cpp)
  config.strength.during_loading = scenario::CrushResponse::soften;
  config.time.stability_check_steps = 200;
  scenario::ProgressReporter quiet("test", true);
  const auto packed = scenario::pack_bed(config, quiet);

  const Outcome plain = compress(config, packed.particles, 1);
  const Outcome blocked = compress(config, packed.particles, 8);
  std::printf("[ measured ] %llu steps, %llu in blocks, %llu blocks taken back, %zu rows, %zu crushed, %llu time-step changes\n",
              static_cast<unsigned long long>(blocked.steps), static_cast<unsigned long long>(blocked.block_steps),
              static_cast<unsigned long long>(blocked.taken_back), blocked.rows, blocked.crushed,
              static_cast<unsigned long long>(blocked.timestep_changes));
  EXPECT_EQ(plain.block_steps, 0u);
  // Blocks took most steps; some were taken back; the run covers what it must cope with.
  EXPECT_GT(blocked.block_steps, blocked.steps / 2);
  EXPECT_GT(blocked.taken_back, 0u);
  EXPECT_GT(blocked.crushed, 0u);
  EXPECT_GT(blocked.timestep_changes, 0u);
  EXPECT_GT(blocked.rows, 50u);
  EXPECT_EQ(blocked.steps, plain.steps);
  EXPECT_EQ(blocked.rows, plain.rows);
  ASSERT_EQ(blocked.values.v.size(), plain.values.v.size());
  const std::size_t differing = scenes::differing_bits(blocked.values.v, plain.values.v);
  EXPECT_EQ(differing, 0u) << differing << " of " << blocked.values.v.size() << " values differ";
}

// Without loading (mode "none": the scene runs for its duration), the stress calls for nothing, and
// the blocks run between the rows taken every so many steps. Until session 33 such a run never
// stepped in blocks (the steps before the stress's next call, "never", plus one wrapped to 0).
TEST(TimeBlocksRun, ARunWithoutLoadingGivesThePlainStepsBits) {
  auto config = scenes::small_bed_config(300);
  config.bed.half_width_x_m = 3 * config.bed.radius_m, config.bed.half_width_y_m = 11 * config.bed.radius_m;
  scenario::ProgressReporter quiet("test", true);
  const auto packed = scenario::pack_bed(config, quiet);
  config.load.mode = scenario::LoadMode::none;
  config.load.duration_s = 4000 * packed.timestep_s;
  const Outcome plain = compress(config, packed.particles, 1);
  const Outcome blocked = compress(config, packed.particles, 8);
  std::printf("[ measured ] %llu steps, %llu in blocks, %zu rows\n", static_cast<unsigned long long>(blocked.steps),
              static_cast<unsigned long long>(blocked.block_steps), blocked.rows);
  EXPECT_EQ(plain.block_steps, 0u);
  EXPECT_GT(blocked.block_steps, blocked.steps / 2);
  EXPECT_EQ(blocked.steps, plain.steps);
  EXPECT_EQ(blocked.rows, plain.rows);
  ASSERT_EQ(blocked.values.v.size(), plain.values.v.size());
  EXPECT_EQ(scenes::differing_bits(blocked.values.v, plain.values.v), 0u);
}

}  // namespace scenario_time_blocks_run_test
}  // namespace
