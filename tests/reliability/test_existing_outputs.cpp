// A results folder (or file) that exists is never overwritten without --force: every subcommand
// that writes results (fit, synth-crush, pack, run, study) refuses with exit status 2 and a
// one-line message before doing any work, and leaves what was there untouched. A resumed run is
// the one exception by design: it appends to the folder it resumes.
#include <gtest/gtest.h>

#include "process_runner.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace reliability_existing_outputs_test {

using namespace pebbledem::reliability;

TEST(ExistingOutputs, EverySubcommandRefusesToOverwriteWithoutForce) {
  const fs::path scratch = scratch_dir("existing");
  const fs::path taken = scratch / "taken";
  fs::create_directories(taken);
  std::ofstream(taken / "precious.txt") << "keep me\n";
  std::ofstream(scratch / "bed.toml") << small_bed_config();
  std::ofstream(scratch / "taken.csv") << "keep me too\n";
  const std::string source = PEBBLEDEM_SOURCE_DIR;
  const std::vector<std::pair<std::string, std::vector<std::string>>> commands{
      {"fit", {"fit", source + "/examples/crush/li4sio4_synthetic.csv", "--material", "li4sio4", "--out", taken.string()}},
      {"synth-crush", {"synth-crush", "--n", "3", "--out", (scratch / "taken.csv").string()}},
      {"pack", {"pack", (scratch / "bed.toml").string(), "--out", taken.string(), "--quiet"}},
      {"run", {"run", (scratch / "bed.toml").string(), "--packing", small_bed_packing().string(), "--out", taken.string(), "--quiet"}},
      {"study", {"study", source + "/examples/paper/study.toml", "--out", taken.string(), "--quiet"}},
  };
  for (const auto& [name, args] : commands) {
    const fs::path log = scratch / (name + ".log");
    EXPECT_EQ(run(args, log), 2) << name << ": " << slurp(log);
    const std::string text = slurp(log);
    EXPECT_NE(text.find("exists"), std::string::npos) << name << ": " << text;
    EXPECT_NE(text.find("--force"), std::string::npos) << name << ": " << text;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << name << " printed more than one line: " << text;
  }
  EXPECT_EQ(slurp(taken / "precious.txt"), "keep me\n");
  EXPECT_EQ(slurp(scratch / "taken.csv"), "keep me too\n");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(taken)) ++entries;
  EXPECT_EQ(entries, 1u) << "a refused command left files behind";
  fs::remove_all(scratch);
}

}  // namespace reliability_existing_outputs_test
}  // namespace
