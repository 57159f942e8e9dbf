// Checkpoint and restart of a packing (`pebbledem pack`, docs/reliability.md): SIGTERM writes a
// checkpoint and exits 143 with the resume command; `pack --resume DIR` then writes packing.csv and
// packing.vtu identical byte for byte to an uninterrupted packing, and removes the checkpoint;
// checkpoints that go with the other command are refused with a one-line error.
#include <gtest/gtest.h>

#include "process_runner.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace reliability_pack_resume_test {

using namespace pebbledem::reliability;

namespace {

// The small bed with a short compaction and relaxation: about 130,000 steps, a few seconds.
const char* kConfig = "[bed]\nn_pebbles = 300\nhalf_width_x_mm = 1.25\nhalf_width_y_mm = 1.0\n"
                      "[pack]\ncompaction_time_ms = 0.5\nmax_relaxation_time_ms = 5\n";

// Starts a packing with a checkpoint every 20,000 steps and stops it with SIGTERM once the first
// is written; returns the exit status.
int interrupted_packing(const fs::path& scratch, const fs::path& out) {
  Child child = spawn({"pack", (scratch / "bed.toml").string(), "--out", out.string(), "--quiet", "--checkpoint-every-steps", "20000"},
                      scratch / "interrupted.log");
  int status = 0;
  for (int i = 0; i < 6000 && !fs::exists(out / "checkpoint.bin"); ++i) {
    if (exited(child, status)) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child.pid, SIGTERM);
  return wait_for(child);
}

}  // namespace

TEST(PackResume, SigtermThenResumeWritesTheUninterruptedPacking) {
  const fs::path scratch = scratch_dir("pack_resume");
  std::ofstream(scratch / "bed.toml") << kConfig;
  const fs::path reference = scratch / "reference", out = scratch / "interrupted";
  ASSERT_EQ(run({"pack", (scratch / "bed.toml").string(), "--out", reference.string(), "--quiet"}, scratch / "reference.log"), 0)
      << slurp(scratch / "reference.log");
  ASSERT_EQ(interrupted_packing(scratch, out), 128 + SIGTERM) << slurp(scratch / "interrupted.log");
  const std::string log = slurp(scratch / "interrupted.log");
  EXPECT_NE(log.find("resume with: pebbledem pack --resume " + out.string()), std::string::npos) << log;
  ASSERT_TRUE(fs::exists(out / "checkpoint.bin"));
  EXPECT_FALSE(fs::exists(out / "packing.csv"));

  // `run --resume` refuses a packing's checkpoint, in one line.
  ASSERT_EQ(run({"run", "--resume", out.string(), "--quiet"}, scratch / "refused.log"), 2) << slurp(scratch / "refused.log");
  const std::string refused = slurp(scratch / "refused.log");
  EXPECT_NE(refused.find("a checkpoint of pebbledem pack: resume it with pebbledem pack --resume"), std::string::npos) << refused;
  EXPECT_EQ(std::count(refused.begin(), refused.end(), '\n'), 1) << refused;

  ASSERT_EQ(run({"pack", "--resume", out.string(), "--quiet"}, scratch / "resumed.log"), 0) << slurp(scratch / "resumed.log");
  for (const char* name : {"packing.csv", "packing.vtu"})
    EXPECT_TRUE(slurp(reference / name) == slurp(out / name)) << name << " differs from the uninterrupted packing's";
  EXPECT_FALSE(fs::exists(out / "checkpoint.bin"));
  EXPECT_NE(slurp(out / "packing_summary.json").find("resumed_at_steps"), std::string::npos);
  fs::remove_all(scratch);
}

}  // namespace reliability_pack_resume_test
}  // namespace
