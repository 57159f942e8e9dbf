// Packing and compression of a small bed, end to end through the scenario layer.
#include <gtest/gtest.h>

#include <omp.h>

#include "scenario/compression.h"
#include "scenario/packing.h"
#include "small_bed.h"

using namespace pebbledem;

namespace {
struct Recorder : scenario::CompressionObserver {
  std::vector<scenario::CompressionSample> samples;
  void on_sample(const scenario::CompressionSample& s) override { samples.push_back(s); }
};
}  // namespace

TEST(SmallBed, PacksAndCompressesOneCycle) {
  auto config = scenes::small_bed_config();
  scenario::ProgressReporter quiet("test", true);
  const double t0 = omp_get_wtime();
  auto packed = scenario::pack_bed(config, quiet);
  const double t1 = omp_get_wtime();
  std::printf("pack: %.2f s, %llu steps, phi_total %.3f phi_bulk %.3f height %.3g m settled %d KE %.3g\n", t1 - t0,
              static_cast<unsigned long long>(packed.steps), packed.packing_fraction_total, packed.packing_fraction_bulk,
              packed.bed_height_m, packed.settled, packed.final_kinetic_energy_J);
  EXPECT_TRUE(packed.settled);
  // Random packings of frictionless-compacted spheres: 0.55-0.66 in the bulk (RCP 0.64).
  EXPECT_GT(packed.packing_fraction_bulk, 0.55);
  EXPECT_LT(packed.packing_fraction_bulk, 0.66);

  auto setup = scenario::make_compression(config, std::move(packed.particles));
  Recorder recorder;
  const auto result = scenario::run_compression(setup, config, recorder, quiet);
  std::printf("compress: %.2f s, %llu steps, strain at peak %.4f residual %.4f Fmax %.3g N I_max %.2e rows %zu\n",
              result.wall_time_s, static_cast<unsigned long long>(result.steps), result.strain_at_peak,
              result.residual_strain, result.max_contact_force_N, result.max_inertial_number, recorder.samples.size());
  EXPECT_TRUE(result.reached_peak);
  EXPECT_TRUE(result.unloaded);
  EXPECT_GT(result.strain_at_peak, 0.0);
  EXPECT_LT(result.residual_strain, result.strain_at_peak);
  EXPECT_GT(result.residual_strain, 0.0);  // granular beds keep a permanent strain after unloading
}
