// End to end: the pebbledem binary's fit and synth-crush on good and bad input, exit codes,
// messages, and that a failed run leaves no output behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

#include "cli_runner.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace cli_fit_cli_test {

namespace {
using pebbledem::cli_test::CommandResult;
using pebbledem::cli_test::slurp;
class FitCli : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("pebbledem_fit_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  CommandResult run(const std::string& args) const { return pebbledem::cli_test::run_pebbledem(dir, args); }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }
  // A synthetic batch through the binary itself.
  fs::path synth(const std::string& name, const std::string& extra = "") const {
    const fs::path p = dir / name;
    const CommandResult r = run("synth-crush --n 12 --seed 9 --out '" + p.string() + "' " + extra);
    EXPECT_EQ(r.status, 0) << r.err;
    return p;
  }
  // Single-quoted for the shell (appended piecewise: GCC 12 warns falsely on "'" + string).
  std::string q(const fs::path& p) const {
    std::string quoted(1, '\'');
    quoted += p.string();
    quoted += '\'';
    return quoted;
  }
};

// A Hertzian curve in long format (pebble, d = 0.5 mm), n samples after a short run-in.
std::string hertz_rows(const std::string& pebble, int n = 60, double d_mm = 0.5) {
  std::string rows;
  for (int i = 0; i < 10; ++i) rows += pebble + "," + std::to_string(d_mm) + "," + std::to_string(i * 1e-4) + ",0\n";
  for (int i = 1; i <= n; ++i) {
    const double u = i * 1e-4;  // mm
    rows += pebble + "," + std::to_string(d_mm) + "," + std::to_string(1e-3 + u) + "," + std::to_string(2000.0 * std::pow(u, 1.5)) + "\n";
  }
  return rows;
}
const std::string kHeader = "pebble,diameter_mm,travel_mm,force_N\n";
}  // namespace

TEST_F(FitCli, SyntheticBatchEndToEnd) {
  const fs::path data = synth("batch.csv", "--truth '" + (dir / "truth.csv").string() + "'");
  const fs::path out = dir / "results";
  const CommandResult r = run("fit " + q(data) + " --material li4sio4 --out " + q(out));
  ASSERT_EQ(r.status, 0) << r.err;
  // The short summary names the anvil assumption.
  EXPECT_NE(r.out.find("anvil: E 210 GPa, nu 0.3 (assumed: hardened steel"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("12 pebbles read"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("kappa (n 12)"), std::string::npos) << r.out;

  const std::string csv = slurp(out / "pebbles.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "pebble,diameter_mm,contact_offset_mm,kappa,E_GPa,r2,crush_force_N,crush_travel_mm,strain_energy_J,bed_critical_force_N,flags,"
            "exponent_n,seating_fraction,samples,in_statistics");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 13);

  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["material"]["name"], "li4sio4");
  EXPECT_DOUBLE_EQ(summary["material"]["E_bulk_GPa"].get<double>(), 90.0);
  EXPECT_DOUBLE_EQ(summary["anvil"]["E_GPa"].get<double>(), 210.0);
  EXPECT_EQ(summary["anvil"]["assumed_default"], true);
  EXPECT_EQ(summary["n"], 12);
  for (const char* key : {"weibull_shape", "weibull_scale", "mean", "std", "ks_D", "ks_p", "classes"}) {
    EXPECT_TRUE(summary["kappa"].contains(key)) << key;
    EXPECT_TRUE(summary["strain_energy_J"].contains(key)) << key;
  }
  EXPECT_EQ(summary["kappa"]["classes"].size(), 10u);
  EXPECT_TRUE(summary["kappa"]["classes"][0].contains("E_GPa"));
  EXPECT_TRUE(summary["skipped"].empty());
  // kappa recovered per pebble within 3 % against the truth file (same order).
  std::istringstream fitted(csv), truth(slurp(dir / "truth.csv"));
  std::string a, b;
  std::getline(fitted, a);
  std::getline(truth, b);
  while (std::getline(fitted, a) && std::getline(truth, b)) {
    const auto cell = [](const std::string& line, int column) {
      std::istringstream s(line);
      std::string c;
      for (int i = 0; i <= column; ++i) std::getline(s, c, ',');
      return std::stod(c);
    };
    EXPECT_NEAR(cell(a, 3) / cell(b, 2), 1.0, 0.03) << a;
  }
  // Complete or absent: no temporary files left.
  for (const auto& entry : fs::directory_iterator(out)) EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  // Plots, when gnuplot is there; otherwise a warning says so.
  if (r.err.find("could not render") == std::string::npos) {
    EXPECT_TRUE(fs::exists(out / "curves.png"));
    EXPECT_TRUE(fs::exists(out / "kappa_histogram.png"));
  }

  // The scan method and --exclude-flagged run too; a second run into the same folder needs --force.
  const CommandResult refused = run("fit " + q(data) + " --material li4sio4 --out " + q(out) + " --method scan");
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("results folder exists and is not empty; choose another --out or pass --force"), std::string::npos);
  const CommandResult scan = run("fit " + q(data) + " --material li4sio4 --out " + q(out) + " --method scan --exclude-flagged --force --no-plots");
  ASSERT_EQ(scan.status, 0) << scan.err;
  EXPECT_NE(scan.out.find("method: scan"), std::string::npos);
  const auto s2 = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s2["method"], "scan");
  EXPECT_EQ(s2["n"].get<int>() + s2["n_left_out"].get<int>(), 12);
  EXPECT_EQ(s2["n_left_out"], s2["n_flagged"]);
}

TEST_F(FitCli, BadSingleFilesFailWithOneLineAndLeaveNothing) {
  struct Case {
    std::string name, text, message;
  };
  const std::vector<Case> cases{
      {"missing.csv", "pebble,diameter_mm,force_N\np,0.5,1\n", "missing.csv:1: missing column travel_mm, travel_um, travel_m (header has: pebble,diameter_mm,force_N)"},
      {"unitless.csv", "pebble,diameter_mm,travel,force_N\np,0.5,0,1\n", "unitless.csv:1: column 'travel' has no known unit"},
      {"text.csv", kHeader + "p,0.5,0,0\np,0.5,0.001,abc\n", "text.csv:3: column 'force_N': expected a finite number, got 'abc'"},
      {"nan.csv", kHeader + "p,0.5,0,0\np,0.5,nan,1\n", "nan.csv:3: column 'travel_mm': expected a finite number, got 'nan'"},
      {"zero_d.csv", kHeader + "p,0,0,0\n", "zero_d.csv:2: column 'diameter_mm': the diameter must be positive, got 0"},
      {"negative_d.csv", kHeader + "p,-0.5,0,0\n", "negative_d.csv:2: column 'diameter_mm': the diameter must be positive, got -0.5"},
      {"few.csv", kHeader + hertz_rows("p", 6), "few.csv: pebble 'p': only 6 samples from the start of the load (line 12) to the crush (line 17), at least 10 needed"},
      {"flat.csv", kHeader + "p,0.5,0,0.01\np,0.5,0.001,-0.01\np,0.5,0.002,0.012\np,0.5,0.003,-0.009\np,0.5,0.004,0.01\np,0.5,0.005,-0.011\n"
                                 "p,0.5,0.006,0.01\np,0.5,0.007,-0.01\np,0.5,0.008,0.009\np,0.5,0.009,-0.01\np,0.5,0.010,0.011\np,0.5,0.011,-0.01\n",
       "flat.csv: pebble 'p': the force never rises clear of the noise"},
      {"ragged.csv", kHeader + "p,0.5,0\n", "ragged.csv:2: expected 4 cells, found 3"},
      {"empty.csv", "\n", "empty.csv: empty file"},
  };
  for (const auto& c : cases) {
    const fs::path file = write(c.name, c.text);
    const fs::path out = dir / ("out_" + c.name);
    const CommandResult r = run("fit " + q(file) + " --material li4sio4 --out " + q(out));
    EXPECT_EQ(r.status, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.name << ": " << r.err;
    // One line after "error:" (warnings may precede it).
    const auto at = r.err.find("error: ");
    ASSERT_NE(at, std::string::npos) << c.name;
    EXPECT_EQ(r.err.find('\n', at), r.err.size() - 1) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
    EXPECT_TRUE(r.out.empty()) << c.name;
  }
  const CommandResult absent = run("fit " + q(dir / "absent.csv") + " --material li4sio4 --out " + q(dir / "o"));
  EXPECT_EQ(absent.status, 2);
  EXPECT_NE(absent.err.find("absent.csv: no such file or folder"), std::string::npos);
  const CommandResult material = run("fit " + q(write("ok.csv", kHeader + hertz_rows("p"))) + " --material unobtainium --out " + q(dir / "o"));
  EXPECT_EQ(material.status, 2);
  EXPECT_NE(material.err.find("--material 'unobtainium': unknown; presets are li4sio4, li2tio3"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST_F(FitCli, BatchSkipsUnusablePebblesUnlessStrict) {
  const fs::path file = write("batch.csv", kHeader + hertz_rows("a") + hertz_rows("b", 60, 0.6) + "c,0.5,0,0\nc,0.5,0.001,oops\n" +
                                               hertz_rows("d", 5) + hertz_rows("e", 80, 0.55));
  const fs::path out = dir / "out";
  const CommandResult r = run("fit " + q(file) + " --material li4sio4 --out " + q(out) + " --no-plots");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: skipped: " + file.string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("column 'force_N': expected a finite number, got 'oops'"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("5 pebbles read from " + file.string() + ": 3 fitted, 2 skipped"), std::string::npos) << r.out;
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  ASSERT_EQ(summary["skipped"].size(), 2u);
  EXPECT_EQ(summary["skipped"][0]["pebble"], "c");
  EXPECT_EQ(summary["skipped"][0]["reason"], file.string() + ":" + std::to_string(10 + 60 + 10 + 60 + 3) +
                                                 ": column 'force_N': expected a finite number, got 'oops'");
  EXPECT_EQ(summary["skipped"][1]["pebble"], "d");
  EXPECT_EQ(summary["n"], 3);

  const fs::path strict_out = dir / "strict";
  const CommandResult strict = run("fit " + q(file) + " --material li4sio4 --out " + q(strict_out) + " --strict");
  EXPECT_EQ(strict.status, 2);
  EXPECT_NE(strict.err.find("--strict: 2 of 5 pebbles unusable"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(strict_out));
}

TEST_F(FitCli, FolderWithNoUsablePebbleFails) {
  write("folder/a.csv", kHeader + hertz_rows("a", 4));
  write("folder/b.csv", "diameter_mm,travel_mm,force_N\n-1,0,0\n");
  const fs::path out = dir / "out";
  const CommandResult r = run("fit " + q(dir / "folder") + " --material li2tio3 --out " + q(out));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no usable pebble among 2 (first problem: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("warning: skipped: " + (dir / "folder" / "b.csv").string() + ":2: column 'diameter_mm': the diameter must be positive"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(FitCli, AnvilAndMaterialOverridesReachTheSummary) {
  const fs::path data = synth("batch.csv", "--material li2tio3 --anvil-E-GPa 220 --anvil-nu 0.27");
  const fs::path out = dir / "out";
  const CommandResult r = run("fit " + q(data) + " --material li2tio3 --anvil-E-GPa 220 --anvil-nu 0.27 --E-bulk-GPa 120 --nu 0.25 --classes 4 "
                    "--energy-per-contact half --force-limit-N 1000 --out " + q(out) + " --no-plots");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("anvil: E 220 GPa, nu 0.27\n"), std::string::npos) << r.out;
  const auto s = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_DOUBLE_EQ(s["material"]["E_bulk_GPa"].get<double>(), 120.0);
  EXPECT_DOUBLE_EQ(s["material"]["poisson_ratio"].get<double>(), 0.25);
  EXPECT_EQ(s["anvil"]["assumed_default"], false);
  EXPECT_EQ(s["kappa"]["classes"].size(), 4u);
  EXPECT_EQ(s["settings"]["energy_per_contact"], "half");
  EXPECT_DOUBLE_EQ(s["settings"]["force_limit_N"].get<double>(), 1000.0);
}

TEST_F(FitCli, SynthCrushRefusesToOverwrite) {
  const fs::path p = synth("s.csv");
  const CommandResult again = run("synth-crush --n 3 --out " + q(p));
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find(p.string() + ": exists; choose another name or pass --force"), std::string::npos);
  EXPECT_EQ(run("synth-crush --n 3 --force --out " + q(p)).status, 0);
  const std::string text = slurp(p);
  EXPECT_EQ(text.substr(0, text.find('\n')), "pebble,diameter_mm,travel_mm,force_N");
}

TEST_F(FitCli, HelpListsTheOptions) {
  const CommandResult r = run("fit --help");
  EXPECT_EQ(r.status, 0);
  for (const char* option : {"--material", "--out", "--force", "--method", "--anvil-E-GPa", "--anvil-nu", "--E-bulk-GPa", "--nu", "--classes",
                             "--exclude-flagged", "--strict"})
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
}

}  // namespace cli_fit_cli_test
}  // namespace
