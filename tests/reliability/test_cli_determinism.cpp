// Determinism at the command line: `pebbledem run` of the same config and packing writes the same
// bytes on 1 and 2 OpenMP threads, and on a repeated run (the engine-level test with rebuilds and
// re-sorts is tests/validation/test_determinism.cpp; this one covers the whole programme:
// loading, peak, unloading, rows, snapshots, contacts at peak). The platen moves 5 times faster
// than in the kill/resume tests, to keep the two-thread run short on a loaded machine.
#include <fmt/format.h>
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

// `pebbledem run` of the small cycle asking for 20 snapshots, with a checkpoint every 100 steps and
// `extra` arguments, twice: into scratch/thread (outputs by the output threads) and scratch/loop
// (PEBBLEDEM_SYNC_OUTPUT=1); `differ` gets the files that differ between the two.
void run_by_thread_and_loop(const fs::path& scratch, const std::string& extra_config, const std::vector<std::string>& extra,
                            int threads, std::vector<std::string>& differ, std::size_t& compared) {
  std::string config = small_bed_config(0.25) + extra_config;
  config.replace(config.find("vtu_snapshots = 2"), 17, "vtu_snapshots = 20");
  std::ofstream(scratch / "bed.toml") << config;
  const auto args = [&](const std::string& name) {
    std::vector<std::string> a{"run", (scratch / "bed.toml").string(), "--packing", small_bed_packing().string(), "--out",
                               (scratch / name).string(), "--quiet", "--threads", "1", "--checkpoint-every-steps", "100"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ASSERT_EQ(run(args("thread"), scratch / "thread.log", threads), 0) << slurp(scratch / "thread.log");
  ::setenv("PEBBLEDEM_SYNC_OUTPUT", "1", 1);
  const int status = run(args("loop"), scratch / "loop.log", threads);
  ::unsetenv("PEBBLEDEM_SYNC_OUTPUT");
  ASSERT_EQ(status, 0) << slurp(scratch / "loop.log");
  differ = differing_outputs(scratch / "thread", scratch / "loop", &compared);
}

// The output thread (io/background_writer.h) writes what the loop would have written itself: a run
// asking for 20 snapshots (9 come: the programme's estimate of its steps) and a checkpoint every
// 100 steps gives the same bytes in every output with it and with PEBBLEDEM_SYNC_OUTPUT=1 (each
// snapshot copied at its step, not read later from a store that has moved on). Tolerance: none.
TEST(CliDeterminism, OutputThreadWritesWhatTheLoopWouldHaveWritten) {
  const fs::path scratch = scratch_dir("output_thread");
  std::vector<std::string> differ;
  std::size_t compared = 0;
  run_by_thread_and_loop(scratch, "", {}, 1, differ, compared);
  if (HasFatalFailure()) return;
  EXPECT_TRUE(differ.empty()) << "output thread vs loop differ: " << ::testing::PrintToString(differ);
  EXPECT_TRUE(fs::exists(scratch / "thread" / "particles_0008.vtu"));  // as many as the programme's step estimate gives
  EXPECT_FALSE(fs::exists(scratch / "thread" / "checkpoint.bin"));  // removed once the outputs were complete
  std::printf("[ measured ] %zu output files identical with the output thread and without\n", compared);
  EXPECT_GE(compared, 13u);
  fs::remove_all(scratch);
}

// The same on 2 thread ranks, where each rank's output thread writes its piece of every snapshot:
// the same bytes as with every piece written in the loop, and particles.pvd lists every snapshot
// (the last one's .pvtu is written when the run ends, once both pieces are on disk) and nothing
// more. The ranks balance by pebble count: balanced by time, the pebbles each piece holds depend
// on the cores' speed (the results do not). Tolerance: none.
TEST(CliDeterminism, SplitRunsPiecesByOutputThreadsMatchTheLoop) {
  const fs::path scratch = scratch_dir("output_thread_ranks");
  std::vector<std::string> differ;
  std::size_t compared = 0;
  run_by_thread_and_loop(scratch, "[parallel]\nbalance = \"count\"\n", {"--ranks", "2"}, 2, differ, compared);
  if (HasFatalFailure()) return;
  EXPECT_TRUE(differ.empty()) << "output threads vs loop differ: " << ::testing::PrintToString(differ);

  const std::string pvd = slurp(scratch / "thread" / "particles.pvd");
  std::size_t listed = 0;
  for (std::size_t at = pvd.find("<DataSet"); at != std::string::npos; at = pvd.find("<DataSet", at + 1)) ++listed;
  std::size_t pvtus = 0, pieces = 0;
  for (const auto& entry : fs::directory_iterator(scratch / "thread")) {
    const std::string name = entry.path().filename().string();
    if (!name.ends_with(".pvtu")) continue;
    ++pvtus;
    EXPECT_NE(pvd.find(name), std::string::npos) << name << " is not in particles.pvd";
    const std::string pvtu = slurp(entry.path());
    for (std::size_t at = pvtu.find("Source=\""); at != std::string::npos; at = pvtu.find("Source=\"", at + 1)) {
      const std::size_t from = at + 8;
      const std::string piece = pvtu.substr(from, pvtu.find('"', from) - from);
      EXPECT_TRUE(fs::exists(scratch / "thread" / piece)) << name << " names " << piece << ", which is missing";
      ++pieces;
    }
  }
  EXPECT_GE(listed, 9u);
  EXPECT_EQ(pvtus, listed);
  EXPECT_GE(pieces, 2 * listed - 1);  // 2 a snapshot; the first may come before the split, whole
  EXPECT_NE(pvd.find(fmt::format("particles_{:04d}.pvtu", listed - 1)), std::string::npos) << "the last snapshot is not listed";
  EXPECT_NE(slurp(scratch / "thread" / "summary.json").find(fmt::format("\"vtu_snapshots\": {}", listed)), std::string::npos);
  std::printf("[ measured ] %zu output files identical with the output threads and without; %zu snapshots listed\n", compared,
              listed);
  fs::remove_all(scratch);
}

}  // namespace reliability_cli_determinism_test
}  // namespace
