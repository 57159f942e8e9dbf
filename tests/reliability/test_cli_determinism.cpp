// Determinism at the command line: `pebbledem run` of the same config and packing writes the same
// bytes on 1 and 2 OpenMP threads, and on a repeated run (the engine-level test with rebuilds and
// re-sorts is tests/validation/test_determinism.cpp; this one covers the whole programme:
// loading, peak, unloading, rows, snapshots, contacts at peak). The platen moves 5 times faster
// than in the kill/resume tests, to keep the two-thread run short on a loaded machine.
#include <gtest/gtest.h>

#include "process_runner.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace reliability_cli_determinism_test {

using namespace pebbledem::reliability;

TEST(CliDeterminism, OneAndTwoThreadsAndRepeatedRunsWriteIdenticalOutputs) {
  const fs::path scratch = scratch_dir("threads");
  std::ofstream(scratch / "bed.toml") << small_bed_config(0.25);
  const auto args = [&](const std::string& name, int threads) {
    return std::vector<std::string>{"run", (scratch / "bed.toml").string(), "--packing", small_bed_packing().string(),
                                    "--out", (scratch / name).string(), "--quiet", "--threads", std::to_string(threads)};
  };
  ASSERT_EQ(run(args("one", 1), scratch / "one.log", 1), 0) << slurp(scratch / "one.log");
  ASSERT_EQ(run(args("two", 2), scratch / "two.log", 2), 0) << slurp(scratch / "two.log");
  ASSERT_EQ(run(args("again", 1), scratch / "again.log", 1), 0) << slurp(scratch / "again.log");
  std::size_t compared = 0;
  const auto threads = differing_outputs(scratch / "one", scratch / "two", &compared);
  EXPECT_TRUE(threads.empty()) << "1 vs 2 threads differ: " << ::testing::PrintToString(threads);
  const auto repeated = differing_outputs(scratch / "one", scratch / "again");
  EXPECT_TRUE(repeated.empty()) << "repeated runs differ: " << ::testing::PrintToString(repeated);
  std::printf("[ measured ] %zu output files identical on 1 and 2 threads and on a repeat\n", compared);
  EXPECT_GE(compared, 5u);
  fs::remove_all(scratch);
}

// The output thread (io/background_writer.h) writes what the loop would have written itself: a run
// asking for 20 snapshots (9 come: the programme's estimate of its steps) and a checkpoint every 100 steps gives the same bytes in every output with it
// and with PEBBLEDEM_SYNC_OUTPUT=1 (each snapshot copied at its step, not read later from a store
// that has moved on). Tolerance: none.
TEST(CliDeterminism, OutputThreadWritesWhatTheLoopWouldHaveWritten) {
  const fs::path scratch = scratch_dir("output_thread");
  std::string config = small_bed_config(0.25);
  config.replace(config.find("vtu_snapshots = 2"), 17, "vtu_snapshots = 20");
  std::ofstream(scratch / "bed.toml") << config;
  const auto args = [&](const std::string& name) {
    return std::vector<std::string>{"run", (scratch / "bed.toml").string(), "--packing", small_bed_packing().string(),
                                    "--out", (scratch / name).string(), "--quiet", "--threads", "1",
                                    "--checkpoint-every-steps", "100"};
  };
  ASSERT_EQ(run(args("thread"), scratch / "thread.log", 1), 0) << slurp(scratch / "thread.log");
  ::setenv("PEBBLEDEM_SYNC_OUTPUT", "1", 1);
  const int status = run(args("loop"), scratch / "loop.log", 1);
  ::unsetenv("PEBBLEDEM_SYNC_OUTPUT");
  ASSERT_EQ(status, 0) << slurp(scratch / "loop.log");
  std::size_t compared = 0;
  const auto differ = differing_outputs(scratch / "thread", scratch / "loop", &compared);
  EXPECT_TRUE(differ.empty()) << "output thread vs loop differ: " << ::testing::PrintToString(differ);
  EXPECT_TRUE(fs::exists(scratch / "thread" / "particles_0008.vtu"));  // as many as the programme's step estimate gives
  EXPECT_FALSE(fs::exists(scratch / "thread" / "checkpoint.bin"));  // removed once the outputs were complete
  std::printf("[ measured ] %zu output files identical with the output thread and without\n", compared);
  EXPECT_GE(compared, 13u);
  fs::remove_all(scratch);
}

}  // namespace reliability_cli_determinism_test
}  // namespace
