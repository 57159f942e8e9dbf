#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "common/error.h"
#include "dem/particles.h"
#include "io/checkpoint.h"
#include "io/line_reader.h"
#include "io/packing_csv.h"
#include "io/table_reader.h"

#include "scratch_dir.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace io_packing_csv_test {

using namespace pebbledem;
namespace fs = std::filesystem;

namespace {

using io_test::scratch;

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

io::Packing parse(const std::string& text, std::size_t max_rows = io::kMaxPackingRows) {
  return io::parse_packing_csv(text, "p.csv", io::PackingDefaults{}, max_rows);
}

std::string error_of(const std::string& text, std::size_t max_rows = io::kMaxPackingRows) {
  try {
    parse(text, max_rows);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError for:\n" << text.substr(0, 200);
  return {};
}

// Bitwise equality: a round trip must not move any double by one ulp, nor lose the sign of zero.
void expect_bits(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[i]), std::bit_cast<std::uint64_t>(b[i])) << what << "[" << i << "]";
}

// Awkward values: non-terminating binary fractions, extremes, a subnormal, negative zero.
dem::ParticleStore awkward_store() {
  dem::ParticleStore s;
  const double third = 1.0 / 3.0;
  s.add({0.1 + 0.2, -third, 1e-300}, 0.25e-3 * (1 + 1e-15), 2400.0 / 7.0, 90e9 / 3.0, 0.24 + 1e-17, 23.5e-6 / 3.0);
  s.add({-0.0, std::numeric_limits<double>::denorm_min(), 1e300}, 1e-7, 3430.0, 124e9, -0.3, 0.0);
  s.add({std::nextafter(1.0, 2.0), -1e-5, 5.0}, std::numeric_limits<double>::max() / 1e10, 1.0, 1e3, 0.49, 1.0);
  s.id = {7, 4294967295u, 0};
  s.vx = {third, -0.0, 1e-12};
  s.vy = {1.0, 2.0, -3.0};
  s.vz = {0.0, -1e-200, 0.5};
  s.wx = {10.0, -third, 0.0};
  s.wy = {0.0, 1e5, 2.0};
  s.wz = {-0.0, 0.1, 0.7};
  return s;
}

}  // namespace

// A distributed start (cli/parallel_run.cpp): each rank makes a store of its block of the rows,
// and the packing's hash (which a checkpoint keeps to refuse a resume from another packing) comes
// from the rows without a store of the whole bed.
TEST(PackingCsv, RowBlocksMakeTheWholeStoreAndTheRowsHashLikeIt) {
  const auto dir = scratch("packing_blocks");
  io::write_packing_csv(dir / "packing.csv", awkward_store());
  io::Packing p = io::read_packing_csv(dir / "packing.csv", io::PackingDefaults{});
  dem::ParticleStore whole, first, rest;
  io::add_to_store(p, whole);
  io::add_to_store(p, first, 0, 1);
  io::add_to_store(p, rest, 1, 99);  // clamped to the rows there are
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(rest.size(), 2u);
  EXPECT_EQ(first.id[0], whole.id[0]);
  EXPECT_EQ(rest.id[1], whole.id[2]);
  expect_bits(rest.x, {whole.x[1], whole.x[2]}, "x");
  EXPECT_EQ(io::packing_hash(p), io::packing_hash(whole));
  p.crush_energy[2] = std::nextafter(p.crush_energy[2], INFINITY);
  EXPECT_NE(io::packing_hash(p), io::packing_hash(whole)) << "the hash ignores a column";
}

TEST(PackingCsv, WriteReadRoundTripIsBitExact) {
  const auto dir = scratch("packing_roundtrip");
  const auto path = dir / "packing.csv";
  const dem::ParticleStore store = awkward_store();
  io::write_packing_csv(path, store);
  const std::string text = io::read_text_file(path);
  EXPECT_TRUE(text.starts_with("id,x_m,y_m,z_m,r_m,density_kg_m3,E_Pa,poisson_ratio,crush_energy_J,vx_m_s,vy_m_s,"
                               "vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s\n7,0.30000000000000004,"))
      << text;
  const io::Packing p = io::read_packing_csv(path, io::PackingDefaults{});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.id, store.id);
  expect_bits(p.x, store.x, "x");
  expect_bits(p.y, store.y, "y");
  expect_bits(p.z, store.z, "z");
  expect_bits(p.radius, store.radius, "radius");
  expect_bits(p.density, store.density, "density");
  expect_bits(p.youngs_modulus, store.youngs_modulus, "E");
  expect_bits(p.poisson_ratio, store.poisson_ratio, "nu");
  expect_bits(p.crush_energy, store.crush_energy, "W");
  expect_bits(p.vx, store.vx, "vx");
  expect_bits(p.vy, store.vy, "vy");
  expect_bits(p.vz, store.vz, "vz");
  expect_bits(p.wx, store.wx, "wx");
  expect_bits(p.wy, store.wy, "wy");
  expect_bits(p.wz, store.wz, "wz");
  EXPECT_TRUE(p.has("E_Pa"));
  EXPECT_TRUE(p.has("id"));

  dem::ParticleStore again;
  io::add_to_store(p, again);
  EXPECT_EQ(again.id, store.id);
  expect_bits(again.wz, store.wz, "store wz");
  expect_bits(again.mass, store.mass, "store mass");
  // Nothing but the file is left in the folder: the write went through a renamed temporary.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(PackingCsv, MinimalSceneTakesDefaultsAndRowOrder) {
  io::PackingDefaults defaults{3000.0, 50e9, 0.2, 1e-5};
  const io::Packing p =
      io::parse_packing_csv("x_m,y_m,z_m,r_m\n0,0,0,0.00025\n0.0006,0,0,0.00025\n", "two.csv", defaults);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.id, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(p.x[1], 0.0006);
  EXPECT_EQ(p.density[0], 3000.0);
  EXPECT_EQ(p.youngs_modulus[1], 50e9);
  EXPECT_EQ(p.poisson_ratio[0], 0.2);
  EXPECT_EQ(p.crush_energy[0], 1e-5);
  EXPECT_EQ(p.vx[0], 0.0);
  EXPECT_EQ(p.wz[1], 0.0);
  EXPECT_FALSE(p.has("E_Pa"));
  EXPECT_FALSE(p.has("vx_m_s"));
  EXPECT_EQ(p.source, "two.csv");
}

TEST(PackingCsv, DefaultsComeFromTheConfigMaterial) {
  scenario::RunConfig config;
  config.material.density_kg_m3 = 3430.0;
  config.material.poisson_ratio = 0.21;
  config.modulus.E_Pa = 60e9;
  const io::PackingDefaults d = io::packing_defaults(config);
  EXPECT_EQ(d.density_kg_m3, 3430.0);
  EXPECT_EQ(d.poisson_ratio, 0.21);
  EXPECT_EQ(d.E_Pa, 60e9);
}

TEST(PackingCsv, ConvertsUnitColumns) {
  const io::Packing p = parse(
      "# a scene in lab units\n"
      "id;x_mm;y_um;z_m;r_mm;density_g_cm3;E_GPa;crush_energy_uJ;vz_mm_s\r\n"
      "\n"
      "3; 1.5 ;250;+0.001;0.25;2.4;90;23.5;-1000\r\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.id[0], 3u);
  EXPECT_EQ(p.x[0], 1.5e-3);
  EXPECT_EQ(p.y[0], 250e-6);
  EXPECT_EQ(p.z[0], 1e-3);
  EXPECT_EQ(p.radius[0], 0.25e-3);
  EXPECT_EQ(p.density[0], 2400.0);
  EXPECT_EQ(p.youngs_modulus[0], 90e9);
  EXPECT_EQ(p.crush_energy[0], 23.5e-6);
  EXPECT_EQ(p.vz[0], -1.0);
  EXPECT_TRUE(p.has("vz_m_s"));
  EXPECT_TRUE(p.has("x_m"));
}

TEST(PackingCsv, AcceptsASpreadsheetByteOrderMarkAndQuotedHeader) {
  const io::Packing p = parse("\xEF\xBB\xBF\"id\",\"x_m\",y_m,z_m,r_m\n5,1,2,3,0.5\n");
  EXPECT_EQ(p.id[0], 5u);
  EXPECT_EQ(p.x[0], 1.0);
}

TEST(PackingCsv, HeaderErrorsNameFileLineAndColumn) {
  EXPECT_EQ(error_of("x_m,y_m,z_m\n0,0,0\n"),
            "p.csv:1: missing column r (write r_m, r_mm or r_um); header has: 'x_m,y_m,z_m'");
  EXPECT_EQ(error_of("x_m,y_m,z_m,rr_m\n0,0,0,1\n"), "p.csv:1: unknown column 'rr_m'; did you mean 'r_m'?");
  EXPECT_EQ(error_of("x_m,y_m,z_m,r_m,colour\n0,0,0,1,2\n"),
            "p.csv:1: unknown column 'colour'; known columns: id,x_m,y_m,z_m,r_m,density_kg_m3,E_Pa,poisson_ratio,"
            "crush_energy_J,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s");
  EXPECT_EQ(error_of("x_m,y_m,z_m,r_m,x_mm\n0,0,0,1,2\n"), "p.csv:1: column 'x_mm' repeats 'x_m'");
  EXPECT_EQ(error_of("id,x_m,y_m,z_m,r_m,id\n"), "p.csv:1: column 'id' appears twice");
  EXPECT_EQ(error_of("x_m,,z_m,r_m\n"), "p.csv:1: empty column name in header (column 2)");
}

TEST(PackingCsv, CellErrorsNameFileLineAndColumn) {
  const std::string h = "# comment\nid,x_m,y_m,z_m,r_m,poisson_ratio,density_kg_m3\n";
  EXPECT_EQ(error_of(h + "0,0,0,0,1,0.2,1\n\n1,0,abc,0,1,0.2,1\n"),
            "p.csv:5: column 'y_m': expected a finite number, got 'abc'");
  EXPECT_EQ(error_of(h + "0,nan,0,0,1,0.2,1\n"), "p.csv:3: column 'x_m': expected a finite number, got 'nan'");
  EXPECT_EQ(error_of(h + "0,0,-inf,0,1,0.2,1\n"), "p.csv:3: column 'y_m': expected a finite number, got '-inf'");
  EXPECT_EQ(error_of(h + "0,0,0,1e999,1,0.2,1\n"), "p.csv:3: column 'z_m': expected a finite number, got '1e999'");
  EXPECT_EQ(error_of(h + "0,0,0,0,,0.2,1\n"), "p.csv:3: column 'r_m': expected a finite number, got ''");
  EXPECT_EQ(error_of(h + "0,0,0,0,0,0.2,1\n"), "p.csv:3: column 'r_m': expected a radius > 0, got 0");
  EXPECT_EQ(error_of(h + "0,0,0,0,-1e-4,0.2,1\n"), "p.csv:3: column 'r_m': expected a radius > 0, got -0.0001");
  EXPECT_EQ(error_of(h + "0,0,0,0,1,0.5,1\n"), "p.csv:3: column 'poisson_ratio': expected a Poisson ratio in (-1, 0.5), got 0.5");
  EXPECT_EQ(error_of(h + "0,0,0,0,1,0.2,-5\n"), "p.csv:3: column 'density_kg_m3': expected a density > 0, got -5");
  EXPECT_EQ(error_of(h + "0,0,0,0,1,0.2\n"), "p.csv:3: expected 7 cells, found 6");
  EXPECT_EQ(error_of(h + "0,0,0,0,1,0.2,1,9\n"), "p.csv:3: expected 7 cells, found 8");
  EXPECT_EQ(error_of(h + "1.5,0,0,0,1,0.2,1\n"), "p.csv:3: column 'id': expected an integer id in [0, 4294967295], got '1.5'");
  EXPECT_EQ(error_of(h + "-1,0,0,0,1,0.2,1\n"), "p.csv:3: column 'id': expected an integer id in [0, 4294967295], got '-1'");
  EXPECT_EQ(error_of(h + "4294967296,0,0,0,1,0.2,1\n"),
            "p.csv:3: column 'id': expected an integer id in [0, 4294967295], got '4294967296'");
  const std::string hostile(5000, '\x01');
  const std::string e = error_of(h + "0,0,0,0," + hostile + ",0.2,1\n");
  EXPECT_LT(e.size(), 200u);
  EXPECT_EQ(e.find('\x01'), std::string::npos);
}

TEST(PackingCsv, DuplicateIdsNameBothLines) {
  EXPECT_EQ(error_of("id,x_m,y_m,z_m,r_m\n7,0,0,0,1\n3,0,0,0,1\n7,1,0,0,1\n"), "p.csv:4: duplicate id 7 (also on line 2)");
  EXPECT_EQ(parse("id,x_m,y_m,z_m,r_m\n7,0,0,0,1\n3,0,0,0,1\n").id, (std::vector<std::uint32_t>{7, 3}));
}

TEST(PackingCsv, EmptyHeaderOnlyAndTooManyRows) {
  EXPECT_EQ(error_of(""), "p.csv: empty file, expected a header line with x_m,y_m,z_m,r_m");
  EXPECT_EQ(error_of("# only\n\n# comments\n"), "p.csv: empty file, expected a header line with x_m,y_m,z_m,r_m");
  EXPECT_EQ(error_of("\nx_m,y_m,z_m,r_m\n"), "p.csv:2: no pebbles: the header has no rows after it");
  const std::string rows = "x_m,y_m,z_m,r_m\n0,0,0,1\n0,0,0,1\n0,0,0,1\n";
  EXPECT_EQ(parse(rows, 3).size(), 3u);
  EXPECT_EQ(error_of(rows + "0,0,0,1\n", 3), "p.csv:5: more than 3 pebbles (the limit)");
  EXPECT_EQ(io::kMaxPackingRows, 50'000'000u);
}

TEST(PackingCsv, LongLinesAreRefusedNotSwallowed) {
  const std::string line(io::kMaxLineBytes + 1, '1');
  EXPECT_EQ(error_of("x_m,y_m,z_m,r_m\n" + line + "\n"), "p.csv:2: line longer than 1048576 bytes");
  const auto dir = scratch("packing_long");
  write_text(dir / "long.csv", "x_m,y_m,z_m,r_m\n" + line);
  try {
    io::read_packing_csv(dir / "long.csv", {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "long.csv").string() + ":2: line longer than 1048576 bytes");
  }
}

TEST(PackingCsv, ReservesNoMoreThanTheFileCanHold) {
  const io::Packing p = parse("x_m,y_m,z_m,r_m\n0,0,0,1\n0,0,0,1\n");
  EXPECT_LE(p.x.capacity(), 8u);
  EXPECT_LE(p.id.capacity(), 8u);
}

TEST(PackingCsv, MissingFileAndUnwritableFolder) {
  try {
    io::read_packing_csv("/nonexistent/packing.csv", {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/packing.csv: no such file");
  }
  EXPECT_THROW(io::write_packing_csv("/nonexistent/dir/packing.csv", awkward_store()), std::runtime_error);
}

TEST(LineReader, StreamsAcrossChunkBoundaries) {
  const auto dir = scratch("line_reader");
  std::string text;
  std::vector<std::string> expected;
  for (int i = 0; i < 20000; ++i) {
    expected.push_back(std::string(static_cast<std::size_t>(i % 37), 'a') + std::to_string(i));
    text += expected.back() + (i % 3 == 0 ? "\r\n" : "\n");
  }
  text += "last line without newline";
  expected.emplace_back("last line without newline");
  write_text(dir / "lines.txt", text);
  io::LineReader reader(dir / "lines.txt", 4096);
  std::string_view line;
  std::size_t n = 0;
  while (reader.next(line)) {
    ASSERT_LT(n, expected.size());
    ASSERT_EQ(line, expected[n]) << "line " << n + 1;
    ++n;
    EXPECT_EQ(reader.line_number(), n);
  }
  EXPECT_EQ(n, expected.size());
  EXPECT_EQ(reader.file_size(), text.size());
}

}  // namespace io_packing_csv_test
}  // namespace
