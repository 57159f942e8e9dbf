// End to end through the binary: pack, run and a reduced study, their outputs' structure, the
// qualitative result of the paper (set B strains more than set A at 6 MPa), and bad input.
#include <gtest/gtest.h>

#include <cstdlib>

#include <nlohmann/json.hpp>

#include "cli_runner.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace cli_bed_cli_test {

namespace fs = std::filesystem;
using pebbledem::cli_test::run_pebbledem;
using pebbledem::cli_test::slurp;

namespace {
class BedCli : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("pebbledem_bed_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string path(const std::string& name) const {
    std::string quoted(1, '\'');
    quoted += (dir / name).string();
    quoted += '\'';
    return quoted;
  }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir / name) << text; }
};

const char* kSmallBed = R"(
[bed]
n_pebbles = 300
half_width_x_mm = 1.675
half_width_y_mm = 1.256
[load]
max_stress_MPa = 1
[output]
stress_rows = 50
vtu_snapshots = 2
)";
}  // namespace

TEST_F(BedCli, RunPacksCompressesAndWritesEveryOutput) {
  write("bed.toml", kSmallBed);
  const auto r = run_pebbledem(dir, "run " + path("bed.toml") + " --out " + path("out") + " --quiet", 1);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* file : {"packing.csv", "stress_strain.csv", "contacts_at_peak.csv", "particles.csv", "summary.json",
                           "particles.pvd", "particles_0000.vtu", "stress_strain.png"})
    EXPECT_TRUE(fs::exists(dir / "out" / file)) << file;
  EXPECT_FALSE(fs::exists(dir / "out" / "stress_strain.csv.partial"));
  const auto summary = nlohmann::json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_TRUE(summary["reached_peak"].get<bool>());
  EXPECT_GT(summary["strain_at_peak"].get<double>(), 0.0);
  // The process's peak RSS in bytes: at least the 4 MB a pebbledem process holds before any bed,
  // and far below a GB for 300 pebbles (a count of KiB or of pages would fail one or the other).
  const double peak = summary["peak_rss_bytes"].get<double>();
  EXPECT_GT(peak, 4e6);
  EXPECT_LT(peak, 1e9);
  EXPECT_DOUBLE_EQ(summary["peak_rss_bytes_per_pebble"].get<double>(), peak / 300.0);
  EXPECT_NE(r.out.find("inertial number"), std::string::npos);
  const std::string header = slurp(dir / "out" / "contacts_at_peak.csv").substr(0, 40);
  EXPECT_EQ(header.rfind("i,j,wall,fn_N,ft_N,overlap_m,E_star_Pa", 0), 0u) << header;

  // The same bed from its packing file: same numbers (packing read back bit-exact).
  const auto again = run_pebbledem(dir, "run " + path("bed.toml") + " --packing " + path("out/packing.csv") + " --out " +
                                            path("again") + " --quiet", 1);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(slurp(dir / "out" / "contacts_at_peak.csv"), slurp(dir / "again" / "contacts_at_peak.csv"));

  // An existing results folder is refused without --force, and left as it was.
  const auto refused = run_pebbledem(dir, "run " + path("bed.toml") + " --out " + path("out") + " --quiet", 1);
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("not empty"), std::string::npos) << refused.err;
}

// The look-ahead (docs/architecture.md) in the packing's relaxations and in the loading cycle:
// `pebbledem run` packs and compresses the same bed with it and without (PEBBLEDEM_NO_LOOK_AHEAD=1),
// on 1 thread and on 2 thread ranks, and every output (the packing, the stress-strain rows, the
// contacts at peak, the final pebbles) has the same bytes. Tolerance: none. A kinetic-energy
// check or a row read half a step on, or a drift with the wrong forces, changes them.
TEST_F(BedCli, LookAheadLeavesEveryOutputUnchanged) {
  write("bed.toml", kSmallBed);
  const char* files[] = {"packing.csv", "stress_strain.csv", "contacts_at_peak.csv", "particles.csv"};
  for (const char* ranks : {"", " --ranks 2"}) {
    for (int off = 0; off < 2; ++off) {
      if (off) ::setenv("PEBBLEDEM_NO_LOOK_AHEAD", "1", 1);
      const std::string out = std::string(off ? "plain" : "ahead") + (*ranks ? "_ranks" : "");
      const auto r = run_pebbledem(dir, "run " + path("bed.toml") + " --out " + path(out) + " --quiet" + ranks, 1);
      ::unsetenv("PEBBLEDEM_NO_LOOK_AHEAD");
      ASSERT_EQ(r.status, 0) << r.err;
    }
    const std::string suffix = *ranks ? "_ranks" : "";
    for (const char* file : files)
      EXPECT_TRUE(slurp(dir / ("ahead" + suffix) / file) == slurp(dir / ("plain" + suffix) / file)) << file << " differs" << ranks;
  }
}

TEST_F(BedCli, BadConfigIsOneLineNamingKey) {
  write("bad.toml", "[contact]\nfricton = 0.3\n");
  const auto r = run_pebbledem(dir, "run " + path("bad.toml") + " --out " + path("out"), 1);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("did you mean 'friction'"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(BedCli, StudyWithMissingConfigFailsBeforeAnySimulation) {
  write("study.toml", "[[bed]]\nlabel = \"A.1\"\nset = \"A\"\nconfig = \"nowhere.toml\"\n");
  const auto r = run_pebbledem(dir, "study " + path("study.toml") + " --out " + path("out"), 1);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nowhere.toml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(BedCli, ReducedPaperStudyGivesSetBSofterThanSetA) {
  // Beds A.1 and B.1 of examples/paper at 300 pebbles: the paper's qualitative result.
  const std::string study = std::string(PEBBLEDEM_SOURCE_DIR) + "/examples/paper/study.toml";
  const auto r = run_pebbledem(dir, "study '" + study + "' --pebbles 300 --beds A.1,B.1 --out " + path("study") + " --quiet --threads 1", 1);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* file : {"table1.csv", "table1.md", "fig4_stress_strain.png", "fig5_contact_force_pdf.png", "report.md",
                           "summary.json", "A.1/stress_strain.csv", "B.1/contacts_at_peak.csv"})
    EXPECT_TRUE(fs::exists(dir / "study" / file)) << file;
  const auto summary = nlohmann::json::parse(slurp(dir / "study" / "summary.json"));
  ASSERT_EQ(summary["beds"].size(), 2u);
  double strain_a = 0, strain_b = 0;
  for (const auto& bed : summary["beds"]) {
    (bed["bed"] == "A.1" ? strain_a : strain_b) = bed["strain_at_peak"].get<double>();
    EXPECT_GE(bed["crushed_percent_sd"].get<double>(), 0.0);
  }
  EXPECT_GT(strain_b, 1.3 * strain_a) << "set B (E mean 49 GPa, truncated) must be clearly softer than set A (90 GPa)";
  const std::string table = slurp(dir / "study" / "table1.csv");
  EXPECT_NE(table.find("crushed_percent_mean"), std::string::npos);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 3);  // header + 2 beds
}

TEST_F(BedCli, AStudysSplitBedWritesTheSerialStudysBytes) {
  // One bed on 2 threads is an uneven round: with --split-from 300 the 300-pebble bed runs split
  // between 2 thread ranks (the path of the full study's last bed, docs/validation.md case M10).
  // Its outputs and the study's table must be the one-thread study's bytes.
  const std::string study = std::string(PEBBLEDEM_SOURCE_DIR) + "/examples/paper/study.toml";
  const std::string common = "study '" + study + "' --pebbles 300 --beds A.1 --split-from 300 --quiet --out ";
  const auto one = run_pebbledem(dir, common + path("one") + " --threads 1", 1);
  ASSERT_EQ(one.status, 0) << one.err;
  const auto two = run_pebbledem(dir, common + path("two") + " --threads 2", 2);
  ASSERT_EQ(two.status, 0) << two.err;
  const auto summary = nlohmann::json::parse(slurp(dir / "two" / "A.1" / "summary.json"));
  ASSERT_TRUE(summary.contains("thread_ranks")) << "the bed did not run split";
  EXPECT_EQ(summary["thread_ranks"].get<int>(), 2);
  EXPECT_FALSE(nlohmann::json::parse(slurp(dir / "one" / "A.1" / "summary.json")).contains("thread_ranks"));
  for (const char* file : {"A.1/stress_strain.csv", "A.1/contacts_at_peak.csv", "A.1/particles.csv", "table1.csv"})
    EXPECT_TRUE(slurp(dir / "two" / file) == slurp(dir / "one" / file)) << file << " differs from the one-thread study's";
}

}  // namespace cli_bed_cli_test
}  // namespace
