// A compression programme on a split bed, under mpirun -np 2 and on 2 thread ranks: what it reports counts the whole bed.
// Tolerance: none (counts). A progress line that counted only the rank's own pebbles printed the
// 1,000,000-pebble run's rate as 4.98 M particle-steps/s where its step times gave 11.9 M.
#include <gtest/gtest.h>

#include "decomposed_bed.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace mpi_split_compression_test {

using namespace pebbledem;

RANKS_TEST(SplitCompression, ProgressCountsEveryRanksPebbles) {
  const auto config = mpitest::bed_config();
  auto setup = mpitest::stirred_bed(0.0);
  const std::size_t whole_bed = setup.simulation.particles().size();
  const auto exchange = mpitest::split(setup.simulation, 1.1);
  const std::size_t own = setup.simulation.particles().size();
  ASSERT_LT(own, whole_bed) << "the bed is not split: the test would not tell the counts apart";

  scenario::CompressionObserver observer;
  scenario::ProgressReporter progress("test", true);
  scenario::CompressionRun run(setup, config, observer, progress);
  constexpr int steps = 20;
  for (int k = 0; k < steps; ++k) run.step();
  const auto state = run.progress_state(0.0);
  EXPECT_EQ(state.particle_steps, static_cast<double>(steps) * static_cast<double>(whole_bed))
      << "this rank owns " << own << " of " << whole_bed << " pebbles";
}

}  // namespace mpi_split_compression_test
}  // namespace
