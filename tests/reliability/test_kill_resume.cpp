// Checkpoint and restart end to end (`pebbledem run`, docs/reliability.md): a run killed with
// SIGKILL at a random moment after its first checkpoint, and killed again at random during its
// resumption, then resumed to the end, writes outputs identical byte for byte to an uninterrupted
// run without checkpoints (which also shows that writing checkpoints leaves the results alone);
// SIGTERM writes a checkpoint and exits 143 with the resume command; checkpoints from another
// config, another version or a damaged file are refused with a one-line error.
#include <gtest/gtest.h>

#include <random>

#include "process_runner.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace reliability_kill_resume_test {

using namespace pebbledem::reliability;

namespace {

class KillResume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = scratch_dir("kill");
    std::ofstream(scratch_ / "bed.toml") << small_bed_config();
    reference_ = scratch_ / "reference";
    const auto start = std::chrono::steady_clock::now();
    const int status = run({"run", (scratch_ / "bed.toml").string(), "--packing", small_bed_packing().string(), "--out",
                            reference_.string(), "--quiet"},
                           scratch_ / "reference.log");
    ASSERT_EQ(status, 0) << slurp(scratch_ / "reference.log");
    reference_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  static void TearDownTestSuite() { fs::remove_all(scratch_); }

  static std::vector<std::string> run_args(const fs::path& out) {
    return {"run", (scratch_ / "bed.toml").string(), "--packing", small_bed_packing().string(), "--out", out.string(), "--quiet",
            "--checkpoint-every-steps", "1500"};
  }
  static std::vector<std::string> resume_args(const fs::path& out) {
    return {"run", "--resume", out.string(), "--quiet", "--checkpoint-every-steps", "1500"};
  }

  // Waits until `dir` holds a checkpoint or the child exited; true if a checkpoint exists.
  static bool wait_for_checkpoint(const Child& child, const fs::path& dir, int& status, bool& ended) {
    ended = false;
    for (int i = 0; i < 4000; ++i) {
      if (fs::exists(dir / "checkpoint.bin")) return true;
      if (exited(child, status)) {
        ended = true;
        return fs::exists(dir / "checkpoint.bin");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  // Kills `child` with SIGKILL after a random delay once a checkpoint exists. Returns true if
  // it was killed, false if it finished first.
  static bool kill_at_random(const Child& child, const fs::path& dir, std::mt19937& rng, double max_delay_s) {
    int status = 0;
    bool ended = false;
    EXPECT_TRUE(wait_for_checkpoint(child, dir, status, ended)) << slurp(child.log);
    if (ended) return false;
    const double delay = std::uniform_real_distribution<double>(0.0, max_delay_s)(rng);
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(child.pid, SIGKILL);
    status = wait_for(child);
    return status == 128 + SIGKILL;
  }

  static fs::path scratch_, reference_;
  static double reference_seconds_;  // wall time of the uninterrupted run: kill delays scale with it
};
fs::path KillResume::scratch_, KillResume::reference_;
double KillResume::reference_seconds_ = 1.0;

}  // namespace

TEST_F(KillResume, SigkillAtRandomMomentsThenResumeGivesIdenticalOutputs) {
  const unsigned seed = std::random_device{}();
  std::printf("[ measured ] kill delays seeded with %u\n", seed);
  std::mt19937 rng(seed);
  fs::path out;
  int kills = 0;
  // First session killed at a random moment; the resumed session killed at random again if it is
  // still running. A kill that comes after the run finished is tried again with shorter delays.
  for (int attempt = 0; attempt < 4 && kills == 0; ++attempt) {
    out = scratch_ / ("killed" + std::to_string(attempt));
    Child first = spawn(run_args(out), scratch_ / "first.log");
    kills += kill_at_random(first, out, rng, 0.8 * reference_seconds_ / (attempt + 1));
  }
  ASSERT_TRUE(fs::exists(out / "checkpoint.bin") || fs::exists(out / "stress_strain.csv")) << slurp(scratch_ / "first.log");
  if (fs::exists(out / "checkpoint.bin")) {
    Child second = spawn(resume_args(out), scratch_ / "second.log");
    kills += kill_at_random(second, out, rng, 0.5 * reference_seconds_);
  }
  if (fs::exists(out / "checkpoint.bin")) {
    const int status = run(resume_args(out), scratch_ / "third.log");
    ASSERT_EQ(status, 0) << slurp(scratch_ / "third.log");
  }
  std::size_t compared = 0;
  const auto differ = differing_outputs(reference_, out, &compared);
  std::printf("[ measured ] %d SIGKILLs survived; %zu output files compared byte for byte\n", kills, compared);
  EXPECT_GE(kills, 1);
  EXPECT_GE(compared, 5u);
  EXPECT_TRUE(differ.empty()) << "differ: " << ::testing::PrintToString(differ);
  EXPECT_FALSE(fs::exists(out / "checkpoint.bin"));
  EXPECT_FALSE(fs::exists(out / "stress_strain.csv.partial"));
}

TEST_F(KillResume, SigtermWritesCheckpointAndExitsWithResumeCommand) {
  const fs::path out = scratch_ / "terminated";
  Child child = spawn(run_args(out), scratch_ / "term.log");
  int status = 0;
  bool ended = false;
  ASSERT_TRUE(wait_for_checkpoint(child, out, status, ended));
  ASSERT_FALSE(ended) << "finished before the signal";
  ::kill(child.pid, SIGTERM);
  status = wait_for(child);
  const std::string log = slurp(scratch_ / "term.log");
  EXPECT_EQ(status, 128 + SIGTERM) << log;
  EXPECT_NE(log.find("resume with: pebbledem run --resume " + out.string()), std::string::npos) << log;
  ASSERT_EQ(run(resume_args(out), scratch_ / "term_resume.log"), 0) << slurp(scratch_ / "term_resume.log");
  const auto differ = differing_outputs(reference_, out);
  EXPECT_TRUE(differ.empty()) << "differ: " << ::testing::PrintToString(differ);
}

// A resumed session (without CONFIG, without --checkpoint-every-steps) keeps checkpointing by the
// clock: the interval travels in the checkpoint's config (it used to be left out with the hash's
// other exclusions, so that a resumed run wrote no checkpoint until it ended).
TEST_F(KillResume, AResumedRunKeepsCheckpointingByTheClock) {
  std::ofstream(scratch_ / "clock.toml") << small_bed_config() << "checkpoint_interval_s = 0.01\n";
  const fs::path out = scratch_ / "clock";
  Child first = spawn({"run", (scratch_ / "clock.toml").string(), "--packing", small_bed_packing().string(), "--out", out.string(),
                       "--quiet"},
                      scratch_ / "clock.log");
  int status = 0;
  bool ended = false;
  ASSERT_TRUE(wait_for_checkpoint(first, out, status, ended));
  ASSERT_FALSE(ended) << "finished before the signal";
  ::kill(first.pid, SIGTERM);
  ASSERT_EQ(wait_for(first), 128 + SIGTERM) << slurp(scratch_ / "clock.log");
  const std::string saved = slurp(out / "checkpoint.bin");
  Child second = spawn({"run", "--resume", out.string(), "--quiet"}, scratch_ / "clock_resume.log");
  bool rewritten = false;
  for (int i = 0; i < 4000 && !rewritten; ++i) {
    if (exited(second, status)) break;
    rewritten = fs::exists(out / "checkpoint.bin") && slurp(out / "checkpoint.bin") != saved;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(rewritten) << "the resumed run wrote no checkpoint by the clock";
  if (!exited(second, status)) ::kill(second.pid, SIGTERM), wait_for(second);
}

TEST_F(KillResume, ForeignOrDamagedCheckpointIsRefused) {
  const fs::path out = scratch_ / "foreign";
  Child child = spawn(run_args(out), scratch_ / "foreign.log");
  int status = 0;
  bool ended = false;
  ASSERT_TRUE(wait_for_checkpoint(child, out, status, ended));
  ::kill(child.pid, SIGTERM);
  wait_for(child);
  ASSERT_TRUE(fs::exists(out / "checkpoint.bin"));
  const std::string good = slurp(out / "checkpoint.bin");
  const auto refused = [&](const std::vector<std::string>& args, const std::string& expected) {
    const fs::path log = scratch_ / "refused.log";
    EXPECT_EQ(run(args, log), 2) << slurp(log);
    const std::string text = slurp(log);
    EXPECT_NE(text.find(expected), std::string::npos) << text;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << "not one line: " << text;
  };

  std::ofstream(scratch_ / "other.toml") << small_bed_config() << "[contact]\nfriction = 0.3\n";
  refused({"run", (scratch_ / "other.toml").string(), "--resume", out.string(), "--quiet"}, "another configuration");

  std::string other_version = good;
  const auto at = other_version.find(PEBBLEDEM_VERSION);
  ASSERT_NE(at, std::string::npos);
  other_version[at] = '9';
  std::ofstream(out / "checkpoint.bin", std::ios::binary) << other_version;
  refused({"run", "--resume", out.string(), "--quiet"}, "checkpoint written by pebbledem 9");

  std::string damaged = good;
  damaged[damaged.size() / 2] = static_cast<char>(damaged[damaged.size() / 2] ^ 0x10);
  std::ofstream(out / "checkpoint.bin", std::ios::binary) << damaged;
  refused({"run", "--resume", out.string(), "--quiet"}, "checksum");

  std::ofstream(out / "checkpoint.bin", std::ios::binary) << good.substr(0, good.size() / 3);
  refused({"run", "--resume", out.string(), "--quiet"}, "truncated");

  // The intact checkpoint still resumes to the reference result.
  std::ofstream(out / "checkpoint.bin", std::ios::binary) << good;
  ASSERT_EQ(run(resume_args(out), scratch_ / "foreign_resume.log"), 0) << slurp(scratch_ / "foreign_resume.log");
  EXPECT_TRUE(differing_outputs(reference_, out).empty());
}

}  // namespace reliability_kill_resume_test
}  // namespace
