// Packing and compression of a small bed, end to end through the scenario layer: the packing
// settles to a random dense packing, one loading cycle reaches the peak and unloads, and at peak
// the forces on the bed balance (issue 3, validation 8, on a small bed).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scenario/compression.h"
#include "scenario/packing.h"
#include "small_bed.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace scenario_small_bed_test {

using namespace pebbledem;

namespace {
struct PeakBalance : scenario::CompressionObserver {
  double platen = 0, bottom = 0, side_friction_on_bed = 0, weight = 0, kinetic = 0, inertial_number = 0;
  void on_peak(const dem::Simulation& sim, const scenario::CompressionSample& s) override {
    const auto& walls = sim.walls();
    const auto& loads = sim.wall_loads();
    const auto shear = sim.wall_shear_loads();
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (walls[w].name == "platen") platen = loads[w].normal;
      else if (walls[w].name == "bottom") bottom = loads[w].normal;
      else side_friction_on_bed += -shear[w].z;  // the walls' friction on the bed, +z up
    }
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) weight += p.mass[i] * 9.81;
    kinetic = s.bed.kinetic_energy_J;
    inertial_number = s.inertial_number;
  }
};
}  // namespace

TEST(SmallBed, PacksCompressesAndBalancesForcesAtPeak) {
  auto config = scenes::small_bed_config();
  scenario::ProgressReporter quiet("test", true);
  auto packed = scenario::pack_bed(config, quiet);
  EXPECT_TRUE(packed.settled);
  // Random packings of frictionless-compacted spheres: 0.58-0.66 in the bulk (RCP 0.64).
  EXPECT_GT(packed.packing_fraction_bulk, 0.58);
  EXPECT_LT(packed.packing_fraction_bulk, 0.66);
  // The packing's own accounting: its phases add up to its steps, the compaction took exactly
  // compaction_time_s / dt steps, and the engine timed its phases and rebuilt its list.
  EXPECT_EQ(packed.compaction_steps + packed.lid_relaxation_steps + packed.settling_steps, packed.steps);
  EXPECT_EQ(packed.compaction_steps, static_cast<std::uint64_t>(std::ceil(config.pack.compaction_time_s / packed.timestep_s)));
  EXPECT_GT(packed.settling_steps, 0u);
  EXPECT_GT(packed.rebuilds, 1u);
  EXPECT_GT(packed.phase_times.forces_s, 0.0);

  auto setup = scenario::make_compression(config, std::move(packed.particles));
  PeakBalance balance;
  const auto result = scenario::run_compression(setup, config, balance, quiet);
  EXPECT_TRUE(result.reached_peak);
  EXPECT_TRUE(result.unloaded);
  EXPECT_GT(result.strain_at_peak, 0.0);
  EXPECT_LT(result.residual_strain, result.strain_at_peak);
  // Vertical equilibrium of the bed at peak: bottom + side-wall friction = platen + weight, to 1 %
  // of the platen force (a wrong wall-load sign or a missing friction term breaks it by far more).
  ASSERT_GT(balance.platen, 0.0);
  EXPECT_NEAR((balance.bottom + balance.side_friction_on_bed) / (balance.platen + balance.weight), 1.0, 0.01);
  // With frictional side walls the bottom carries less than the platen, as in any oedometer.
  EXPECT_LT(balance.bottom, balance.platen);
  EXPECT_GT(balance.side_friction_on_bed, 0.0);
  // Quasi-static by its own inertial number at peak.
  EXPECT_LT(balance.inertial_number, 1e-3);
}

// [pack] local_damping drains the slow collective modes of the frictionless compaction and the
// settling: the same small bed comes to rest in far fewer steps (measured 71,772 against 202,172,
// most of the saving in the relaxation under the lid and the settling), still a random dense
// packing. The damped bed is a little denser (total 0.6255 against 0.6126: the undamped bed,
// released from under the lid, springs up and loosens); a damping of the wrong sign pumps energy
// in and never settles.
TEST(SmallBed, LocalDampingPacksTheSameBedInFewerSteps) {
  scenario::ProgressReporter quiet("test", true);
  auto undamped_config = scenes::small_bed_config();
  auto damped_config = undamped_config;
  damped_config.pack.local_damping = 0.7;
  const auto undamped = scenario::pack_bed(undamped_config, quiet);
  const auto damped = scenario::pack_bed(damped_config, quiet);
  ASSERT_TRUE(undamped.settled);
  ASSERT_TRUE(damped.settled);
  EXPECT_EQ(damped.compaction_steps, undamped.compaction_steps);
  EXPECT_LT(static_cast<double>(damped.steps), 0.5 * static_cast<double>(undamped.steps))
      << damped.steps << " against " << undamped.steps;
  EXPECT_GT(damped.packing_fraction_bulk, 0.58);
  EXPECT_LT(damped.packing_fraction_bulk, 0.66);
  EXPECT_NEAR(damped.packing_fraction_total, undamped.packing_fraction_total, 0.03);
}

}  // namespace scenario_small_bed_test
}  // namespace
