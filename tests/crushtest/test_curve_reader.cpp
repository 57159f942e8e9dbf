// Reading crush tests: long format, Zwick exports, folders; and the one-line messages for bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "crushtest/curve_reader.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace crushtest_curve_reader_test {

using namespace pebbledem;
using namespace pebbledem::crushtest;
namespace fs = std::filesystem;

namespace {
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

struct TempDir {
  fs::path path;
  TempDir() : path(fs::temp_directory_path() / ("pebbledem_reader_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                                "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(path / name) << text; }
};
}  // namespace

TEST(LongFormat, ReadsUnitsFromColumnNamesAndGroupsPebbles) {
  const auto pebbles = parse_long_format(
      "pebble,diameter_um,travel_um,force_N\n"
      "a,500,0,0.0\n"
      "b,1000,0,0.1\n"
      "a,500,2.5,1.5\n",
      "t.csv", "t");
  ASSERT_EQ(pebbles.size(), 2u);
  ASSERT_TRUE(pebbles[0].curve);
  const CrushCurve& a = *pebbles[0].curve;
  EXPECT_EQ(a.pebble, "a");
  EXPECT_DOUBLE_EQ(a.diameter_m, 500e-6);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_DOUBLE_EQ(a.travel_m[1], 2.5e-6);
  EXPECT_DOUBLE_EQ(a.force_N[1], 1.5);
  EXPECT_EQ(a.line[1], 4u);
  EXPECT_DOUBLE_EQ(pebbles[1].curve->diameter_m, 1e-3);

  // Metres and millimetres, case-insensitive names, no pebble column: one pebble named by default.
  const auto single = parse_long_format("Diameter_m,Travel_mm,Force_N\n0.001,0.01,2\n", "s.csv", "s");
  ASSERT_EQ(single.size(), 1u);
  EXPECT_EQ(single[0].pebble, "s");
  EXPECT_DOUBLE_EQ(single[0].curve->diameter_m, 1e-3);
  EXPECT_DOUBLE_EQ(single[0].curve->travel_m[0], 1e-5);
}

TEST(LongFormat, StructuralFaultsNameTheFileAndHeader) {
  EXPECT_EQ(message_of([] { parse_long_format("pebble,diameter_mm,force_N\np,1,2\n", "x.csv", "x"); }),
            "x.csv:1: missing column travel_mm, travel_um, travel_m (header has: pebble,diameter_mm,force_N)");
  EXPECT_EQ(message_of([] { parse_long_format("pebble,diameter_mm,travel,force_N\np,1,2,3\n", "x.csv", "x"); }),
            "x.csv:1: column 'travel' has no known unit; name it one of travel_mm, travel_um, travel_m");
  EXPECT_EQ(message_of([] { parse_long_format("pebble,diameter_mm,travel_mm,travel_um,force_N\np,1,2,3,4\n", "x.csv", "x"); }),
            "x.csv:1: more than one travel column ('travel_mm', 'travel_um'); keep one of travel_mm, travel_um, travel_m");
  EXPECT_EQ(message_of([] { parse_long_format("pebble,diameter_mm,travel_mm,force_N\n", "x.csv", "x"); }), "x.csv: header only, no data rows");
  EXPECT_EQ(message_of([] { parse_long_format("pebble,diameter_mm,travel_mm,force_N\np,1,2\n", "x.csv", "x"); }),
            "x.csv:2: expected 4 cells, found 3");
}

TEST(LongFormat, BadCellsMakeOnlyTheirPebbleUnusable) {
  const auto pebbles = parse_long_format(
      "pebble,diameter_mm,travel_mm,force_N\n"
      "good,0.5,0,0\n"
      "text,0.5,0,abc\n"
      "nan,0.5,nan,1\n"
      "zero,0,0,1\n"
      "negative,-0.5,0,1\n"
      "changes,0.5,0,1\n"
      "changes,0.6,0.001,2\n"
      "good,0.5,0.001,1\n",
      "bad.csv", "bad");
  ASSERT_EQ(pebbles.size(), 6u);
  EXPECT_TRUE(pebbles[0].curve);
  EXPECT_EQ(pebbles[0].curve->size(), 2u);
  EXPECT_EQ(pebbles[1].problem, "bad.csv:3: column 'force_N': expected a finite number, got 'abc'");
  EXPECT_EQ(pebbles[2].problem, "bad.csv:4: column 'travel_mm': expected a finite number, got 'nan'");
  EXPECT_EQ(pebbles[3].problem, "bad.csv:5: column 'diameter_mm': the diameter must be positive, got 0");
  EXPECT_EQ(pebbles[4].problem, "bad.csv:6: column 'diameter_mm': the diameter must be positive, got -0.5");
  EXPECT_EQ(pebbles[5].problem, "bad.csv:8: column 'diameter_mm': pebble 'changes' changes diameter from its value at line 7 (0.6)");
  for (std::size_t i = 1; i < pebbles.size(); ++i) EXPECT_FALSE(pebbles[i].curve) << i;
}

TEST(ZwickExport, CommaSeparatedWithHeader) {
  const auto loaded = parse_zwick_export(
      "\"Maximum force\",8.91432,\"N\"\n"
      "\"Gage length \",0.463305,\"mm\"\n"
      "\"Strain energy\",0.027637,\"mJ\"\n"
      "\"Deformation at maximum force\",0.00805998,\"mm\"\n"
      "\"Standard travel\",\"Standard force\"\n"
      "\"mm\",\"N\"\n"
      "0,0.181056\n"
      "1.5e-006,0.19\n",
      "z.TXT", "z");
  ASSERT_TRUE(loaded.curve) << loaded.problem;
  const CrushCurve& c = *loaded.curve;
  EXPECT_DOUBLE_EQ(c.diameter_m, 0.463305e-3);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_DOUBLE_EQ(c.travel_m[1], 1.5e-9);
  EXPECT_DOUBLE_EQ(c.force_N[0], 0.181056);
  EXPECT_EQ(c.line[1], 8u);
  EXPECT_DOUBLE_EQ(*c.machine.max_force_N, 8.91432);
  EXPECT_DOUBLE_EQ(*c.machine.strain_energy_J, 0.027637e-3);
  EXPECT_DOUBLE_EQ(*c.machine.travel_at_max_force_m, 0.00805998e-3);
  EXPECT_FALSE(c.machine.preload_N);
}

TEST(ZwickExport, TabSeparatedWithDecimalCommasAndPreload) {
  const auto loaded = parse_zwick_export(
      "\"Maximum force\"\t32,7541\t\"N\"\r\n"
      "\"Gage length \"\t0,746931\t\"mm\"\r\n"
      "\"Pre-load\"\t0,1\t\"N\"\r\n"
      "\"Standard travel\"\t\"Standard force\"\r\n"
      "\"mm\"\t\"N\"\r\n"
      "0\t0,202735\r\n"
      "-4,30271e-007\t0,202939\r\n",
      "ipr.TXT", "ipr");
  ASSERT_TRUE(loaded.curve) << loaded.problem;
  EXPECT_DOUBLE_EQ(loaded.curve->diameter_m, 0.746931e-3);
  EXPECT_DOUBLE_EQ(loaded.curve->travel_m[1], -4.30271e-10);
  EXPECT_DOUBLE_EQ(loaded.curve->force_N[1], 0.202939);
  EXPECT_DOUBLE_EQ(*loaded.curve->machine.preload_N, 0.1);
  EXPECT_FALSE(loaded.curve->machine.strain_energy_J);
}

TEST(ZwickExport, ProblemsNameFileAndLine) {
  const std::string head = "\"Gage length \",0.5,\"mm\"\n\"Standard travel\",\"Standard force\"\n\"mm\",\"N\"\n";
  EXPECT_EQ(parse_zwick_export(head + "0,0.1\n0.001,x\n", "z.TXT", "z").problem, "z.TXT:5: force: expected a finite number, got 'x'");
  EXPECT_EQ(parse_zwick_export(head + "0,0.1\n0.001\n", "z.TXT", "z").problem, "z.TXT:5: expected 2 cells, found 1");
  EXPECT_EQ(parse_zwick_export("\"Standard travel\",\"Standard force\"\n\"mm\",\"N\"\n0,1\n", "z.TXT", "z").problem,
            "z.TXT: no \"Gage length\" header line (the pebble diameter)");
  EXPECT_EQ(parse_zwick_export("\"Gage length \",0,\"mm\"\n\"Standard travel\",\"Standard force\"\n\"mm\",\"N\"\n0,1\n", "z.TXT", "z").problem,
            "z.TXT:1: \"Gage length\" (the pebble diameter) must be positive");
  EXPECT_EQ(parse_zwick_export("\"Gage length \",0.5,\"mm\"\n\"Standard travel\",\"Standard force\"\n\"inch\",\"N\"\n0,1\n", "z.TXT", "z").problem,
            "z.TXT:3: expected the unit line under line 2 (travel in mm, um or m; force in N, kN or mN), got '\"inch\",\"N\"'");
  EXPECT_EQ(parse_zwick_export("\"Gage length \",0.5,\"mm\"\n\"Time\",\"Stress\"\n", "z.TXT", "z").problem,
            "z.TXT:2: expected a column line naming the travel and force columns (e.g. \"Standard travel\",\"Standard force\"), got "
            "'\"Time\",\"Stress\"'");
  EXPECT_EQ(parse_zwick_export("\"Gage length \",0.5,\"mm\"\n", "z.TXT", "z").problem,
            "z.TXT: no data: expected a column line, a unit line and force-travel rows");
}

TEST(CurveInput, FolderInNaturalOrderSkippingSubfoldersAndOtherFiles) {
  TempDir dir;
  const std::string zwick = "\"Gage length \",0.5,\"mm\"\n\"Standard travel\",\"Standard force\"\n\"mm\",\"N\"\n0,0.1\n0.001,1\n";
  dir.write("p_10.TXT", zwick);
  dir.write("p_2.txt", zwick);
  dir.write("p_1.csv", "diameter_mm,travel_mm,force_N\n0.5,0,0\n0.5,0.001,1\n");
  dir.write("p_3.TXT", "\"Standard travel\",\"Standard force\"\n");
  dir.write("README.md", "not data");
  fs::create_directories(dir.path / "bad_pebbles");
  const CurveInput input = read_crush_input(dir.path);
  ASSERT_EQ(input.pebbles.size(), 4u);
  EXPECT_EQ(input.pebbles[0].pebble, "p_1");
  EXPECT_EQ(input.pebbles[1].pebble, "p_2");
  EXPECT_EQ(input.pebbles[2].pebble, "p_3");
  EXPECT_EQ(input.pebbles[3].pebble, "p_10");
  EXPECT_TRUE(input.pebbles[0].curve && input.pebbles[1].curve && input.pebbles[3].curve);
  EXPECT_FALSE(input.pebbles[2].curve);
  EXPECT_NE(input.pebbles[2].problem.find("p_3.TXT"), std::string::npos);
  ASSERT_EQ(input.notes.size(), 1u);
  EXPECT_NE(input.notes[0].find("subfolder 'bad_pebbles' not read"), std::string::npos);
}

TEST(CurveInput, FatalProblems) {
  TempDir dir;
  EXPECT_EQ(message_of([&] { read_crush_input(dir.path / "absent.csv"); }), (dir.path / "absent.csv").string() + ": no such file or folder");
  EXPECT_EQ(message_of([&] { read_crush_input(dir.path); }), dir.path.string() + ": folder holds no .csv or .txt crush-test files");
  dir.write("empty.csv", " \n");
  EXPECT_EQ(message_of([&] { read_crush_input(dir.path / "empty.csv"); }), (dir.path / "empty.csv").string() + ": empty file");
}

TEST(CurveInput, NaturalOrder) {
  EXPECT_TRUE(natural_less("p2", "p10"));
  EXPECT_FALSE(natural_less("p10", "p2"));
  EXPECT_TRUE(natural_less("a", "b"));
  EXPECT_TRUE(natural_less("p02", "p3"));
  EXPECT_TRUE(natural_less("p", "p1"));
  EXPECT_FALSE(natural_less("p1", "p1"));
}

TEST(CurveInput, FormatToldByContent) {
  // A long-format header names two or more of its columns, even with one misnamed; a Zwick export
  // starts with a quoted key and a value.
  EXPECT_TRUE(looks_like_long_format("pebble,diameter_mm,travel_mm,force_N\n"));
  EXPECT_TRUE(looks_like_long_format("# comment\n\"pebble\";\"diameter_mm\";\"force_N\"\n"));
  EXPECT_TRUE(looks_like_long_format("pebble,diameter_mm,travel,force_N\n"));
  EXPECT_FALSE(looks_like_long_format("\"Maximum force\",8.91432,\"N\"\n"));
  EXPECT_FALSE(looks_like_long_format("\"Standard travel\",\"Standard force\"\n"));
  EXPECT_FALSE(looks_like_long_format(""));
}

}  // namespace crushtest_curve_reader_test
}  // namespace
