// `pebbledem bench` end to end on the shipped 300-pebble packing (docs/validation.md, case M10):
// the same compression steps on 1 and 2 OpenMP threads and on 2 thread ranks must end in the same
// state, bit for bit (the checksum of every pebble's position, velocity, spin and force in id
// order; for the ranks, of the state gathered from them). Tolerance: none. A split that lost one
// pair across its face, or summed a pebble's forces in another order, would change the checksum.
#include <gtest/gtest.h>

#include <cstdlib>

#include <nlohmann/json.hpp>

#include "cli_runner.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace cli_bench_cli_test {

namespace fs = std::filesystem;
using pebbledem::cli_test::run_pebbledem;
using pebbledem::cli_test::slurp;

// A fresh scratch folder with the config of the shipped 300-pebble packing in it (bed.toml).
void write_small_bed(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "bed.toml") << "[bed]\nn_pebbles = 300\nhalf_width_x_mm = 1.25\nhalf_width_y_mm = 1.0\n"
                                     "[load]\nplaten_velocity_m_s = 0.5\n";
}

fs::path shipped_packing() { return fs::path(PEBBLEDEM_SOURCE_DIR) / "tests" / "reliability" / "data" / "bed300_packing.csv"; }

TEST(BenchCli, ThreadsAndThreadRanksEndInTheSameState) {
  const fs::path dir = fs::temp_directory_path() / "pebbledem_bench_cli";
  write_small_bed(dir);
  const fs::path packing = shipped_packing();
  const auto r = run_pebbledem(dir, "bench '" + (dir / "bed.toml").string() + "' --packing '" + packing.string() + "' --cache '" +
                                        (dir / "cache").string() + "' --preload-Pa 0 --threads 1,2 --ranks 2 --steps 400 --warmup 10 "
                                        "--repeats 1 --quiet --json '" + (dir / "bench.json").string() + "'");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("2 ranks"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bitwise identical for every thread count, rank count and repeat: yes"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(dir / "bench.json"));
  ASSERT_EQ(j["runs"].size(), 3u);
  EXPECT_EQ(j["runs"][2]["ranks"], 2);
  EXPECT_EQ(j["runs"][0]["checksum"], j["runs"][2]["checksum"]);
  EXPECT_EQ(j["runs"][0]["checksum"], j["runs"][1]["checksum"]);
  EXPECT_TRUE(j["bitwise_identical_across_threads"].get<bool>());
  fs::remove_all(dir);
}

// The kernel's inputs are staged by AVX-512 transposes where the CPU has them and by scalar copies
// otherwise (PEBBLEDEM_NO_AVX512=1 forces the scalar ones): both must stage the same values, so the
// runs end in the same state, bit for bit. Tolerance: none. A transpose that put one pebble's value
// in another's lane, or a group in the wrong column, would change the checksum. (On a CPU without
// AVX-512 both runs take the scalar path and the test only checks determinism.)
TEST(BenchCli, VectorAndScalarStagingEndInTheSameState) {
  const fs::path dir = fs::temp_directory_path() / "pebbledem_bench_cli_staging";
  write_small_bed(dir);
  const fs::path packing = shipped_packing();
  std::string checksum[2];
  for (int scalar = 0; scalar < 2; ++scalar) {
    if (scalar) ::setenv("PEBBLEDEM_NO_AVX512", "1", 1);
    const fs::path json = dir / ("bench" + std::to_string(scalar) + ".json");
    const auto r = run_pebbledem(dir, "bench '" + (dir / "bed.toml").string() + "' --packing '" + packing.string() + "' --cache '" +
                                          (dir / "cache").string() + "' --preload-Pa 0 --threads 1 --steps 400 --warmup 10 "
                                          "--repeats 1 --quiet --json '" + json.string() + "'");
    ::unsetenv("PEBBLEDEM_NO_AVX512");
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    checksum[scalar] = nlohmann::json::parse(slurp(json))["runs"][0]["checksum"].get<std::string>();
  }
  EXPECT_EQ(checksum[0], checksum[1]);
  fs::remove_all(dir);
}

// `pebbledem scale` (the scale-out benchmark of bench/two_cores.sh and bench/mpi_scaling.sh) on the
// shipped 300-pebble packing: serially and on 2 thread ranks, with the look-ahead on every step but
// the last, the final state has the same checksum (tolerance: none), and the ranks' CPU time in
// their messages is taken only with --work-cpu (two system calls a message otherwise paid every
// step): without it the work CPU figure is all the CPU time, with it less.
TEST(BenchCli, ScaleOnThreadRanksEndsInTheSerialStateAndTimesMessagesOnlyWhenAsked) {
  const fs::path dir = fs::temp_directory_path() / "pebbledem_scale_cli";
  write_small_bed(dir);
  const fs::path packing = shipped_packing();
  const auto scale = [&](const std::string& extra, const std::string& name) {
    const fs::path json = dir / (name + ".json");
    const auto r = run_pebbledem(dir, "scale '" + (dir / "bed.toml").string() + "' --packing '" + packing.string() +
                                          "' --steps 300 --warmup 10 --repeats 1 --json '" + json.string() + "' " + extra, 1);
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    return nlohmann::json::parse(slurp(json));
  };
  const auto serial = scale("", "serial"), ranks = scale("--ranks 2", "ranks"), timed = scale("--ranks 2 --work-cpu", "timed");
  EXPECT_EQ(ranks["ranks"], 2);
  EXPECT_EQ(serial["checksum"], ranks["checksum"]);
  EXPECT_EQ(serial["checksum"], timed["checksum"]);
  EXPECT_FALSE(ranks["work_cpu_measured"].get<bool>());
  EXPECT_EQ(ranks["rank_work_cpu_seconds_per_step"], ranks["rank_cpu_seconds_per_step"]);
  ASSERT_TRUE(timed["work_cpu_measured"].get<bool>());
  for (int r = 0; r < 2; ++r)
    EXPECT_LT(timed["rank_work_cpu_seconds_per_step"][r].get<double>(), timed["rank_cpu_seconds_per_step"][r].get<double>()) << r;
  fs::remove_all(dir);
}

}  // namespace cli_bench_cli_test
}  // namespace
