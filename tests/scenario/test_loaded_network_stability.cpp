// The contact-network time-step check on a loaded bed (docs/physics.md 3.2): the small bed (600
// pebbles) taken to the paper's 6 MPa and back at the paper's platen speed, once with the
// a-priori step kept ([time] stability_check_steps = 0), once with the default check, and once
// with the check at half its step (stability_safety_factor 0.4): the reference of a step small
// enough not to matter.
//
// Measured (Release, one thread, about 65 s CPU): with the a-priori step 4.41e-8 s the rotations
// of the most loaded pebbles go unstable on unloading, and the largest kinetic energy on unloading
// is 703x that of the bed's own affine motion at 1 MPa (about 6e-9 J); with the check the step
// drops to 2.9e-8 s under load and the ratio is 4.8, at half that step 5.7: what is left is the
// bed's own unloading (pebbles slipping as the load comes off), which the step does not change.
// That level depends on the packing: 1.5 with the packing of the lists by id (before session 22),
// 1.8 to 4.8 for others (packing seeds 1 to 3, and the pairs listed the other way along y), while
// without the check 30x to 1,035x. Bounds: above 15x without the check (the bed is loaded enough
// for the instability to matter), with it within 1.5x of the half-step reference (the step no
// longer matters) and below 10x.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "scenario/compression.h"
#include "scenario/packing.h"
#include "small_bed.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace scenario_loaded_network_stability_test {

using namespace pebbledem;

namespace {

struct EnergyTrace : scenario::CompressionObserver {
  double affine = 0;        // kinetic energy at the first loading row above 1 MPa (affine motion)
  double max_unloading = 0;
  void on_sample(const scenario::CompressionSample& s) override {
    if (s.phase == "loading" && affine == 0 && s.bed.platen_stress_Pa > 1e6) affine = s.bed.kinetic_energy_J;
    if (s.phase == "unloading") max_unloading = std::max(max_unloading, s.bed.kinetic_energy_J);
  }
};

struct Outcome {
  double energy_ratio;  // largest kinetic energy on unloading over the affine level
  scenario::CompressionResult result;
};

Outcome cycle(const scenario::RunConfig& config, const dem::ParticleStore& packing) {
  scenario::ProgressReporter quiet("test", true);
  auto setup = scenario::make_compression(config, packing);
  EnergyTrace trace;
  auto result = scenario::run_compression(setup, config, trace, quiet);
  return {trace.affine > 0 ? trace.max_unloading / trace.affine : 0.0, result};
}

}  // namespace

TEST(LoadedNetworkStability, CheckKeepsTheUnloadingBedCalm) {
  auto config = scenes::small_bed_config();
  config.load.max_stress_Pa = 6e6;
  config.load.platen_velocity_m_s = 0.02;
  config.output.stress_rows = 400;
  scenario::ProgressReporter quiet("test", true);
  const auto packed = scenario::pack_bed(config, quiet);
  ASSERT_TRUE(packed.settled);

  auto fixed = config;
  fixed.time.stability_check_steps = 0;
  const Outcome without = cycle(fixed, packed.particles);
  const Outcome with = cycle(config, packed.particles);
  auto halved = config;
  halved.time.stability_safety_factor = 0.5 * config.time.stability_safety_factor;
  const Outcome reference = cycle(halved, packed.particles);
  std::printf("[ measured ] unloading kinetic energy / affine level: %.1f with the a-priori step, %.1f with the check "
              "(step %.3g to %.3g s, %llu changes, smallest critical %.3g s), %.1f at half its step; strain at 6 MPa "
              "%.4f %% vs %.4f %% and %.4f %%\n",
              without.energy_ratio, with.energy_ratio, with.result.min_timestep_s, with.result.max_timestep_s,
              static_cast<unsigned long long>(with.result.timestep_changes), with.result.min_critical_timestep_s,
              reference.energy_ratio, 100 * without.result.strain_at_peak, 100 * with.result.strain_at_peak,
              100 * reference.result.strain_at_peak);
  ASSERT_TRUE(without.result.reached_peak && with.result.reached_peak && with.result.unloaded && reference.result.unloaded);
  EXPECT_GT(without.energy_ratio, 15.0);
  EXPECT_LT(with.energy_ratio, 1.5 * reference.energy_ratio);
  EXPECT_LT(with.energy_ratio, 10.0);
  // The check lowers the step under load and never raises it above the a-priori one.
  EXPECT_GT(with.result.timestep_changes, 0u);
  EXPECT_LT(with.result.min_timestep_s, 0.8 * with.result.max_timestep_s);
  EXPECT_DOUBLE_EQ(without.result.min_timestep_s, without.result.max_timestep_s);
}

}  // namespace scenario_loaded_network_stability_test
}  // namespace
