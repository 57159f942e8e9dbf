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
#include "small_bed.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace scenario_look_ahead_test {

using namespace pebbledem;
using StepEnd = dem::Simulation::StepEnd;

namespace {
struct Values : scenario::CompressionObserver {
  std::vector<double> v;
  void add(const scenario::CompressionSample& s) {
    const auto& b = s.bed;
    v.insert(v.end(), {b.time_s, b.platen_position_m, b.platen_stress_Pa, b.bottom_stress_Pa, b.side_wall_stress_Pa,
                       b.packing_fraction, b.coordination_number, b.mean_contact_force_N, b.max_contact_force_N,
                       b.kinetic_energy_J, s.strain, s.crushed_fraction});
    v.insert(v.end(), b.stress_Pa.begin(), b.stress_Pa.end());
  }
  void on_sample(const scenario::CompressionSample& s) override { add(s); }
  void on_peak(const dem::Simulation&, const scenario::CompressionSample& s) override { add(s); }
};

struct Outcome {
  Values values;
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
  const auto& s = setup.simulation.particles();
  std::vector<std::size_t> at(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) at[s.id[i]] = i;
  for (std::size_t id = 0; id < s.size(); ++id)
    for (const auto* a : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz, &s.fx, &s.fz, &s.tx})
      out.values.v.push_back((*a)[at[id]]);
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
  std::size_t differing = 0;
  for (std::size_t k = 0; k < ahead.values.v.size(); ++k)
    differing += std::memcmp(&ahead.values.v[k], &settled.values.v[k], sizeof(double)) != 0;
  EXPECT_EQ(differing, 0u) << differing << " of " << ahead.values.v.size() << " values differ";
}

}  // namespace scenario_look_ahead_test
}  // namespace
