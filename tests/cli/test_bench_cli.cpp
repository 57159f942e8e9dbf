// `pebbledem bench` end to end on the shipped 300-pebble packing (docs/validation.md, case M10):
// the same compression steps on 1 and 2 OpenMP threads and on 2 thread ranks must end in the same
// state, bit for bit (the checksum of every pebble's position, velocity, spin and force in id
// order; for the ranks, of the state gathered from them). Tolerance: none. A split that lost one
// pair across its face, or summed a pebble's forces in another order, would change the checksum.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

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

// The peak memory a run reports is its own, whatever started it. Linux carries getrusage's
// ru_maxrss across exec, so a run started straight (posix_spawn, as Python's subprocess does) from
// a process holding 256 MiB reported at least 256 MiB. The same bench is started from this process
// before and after it touches a 256 MiB ballast; the two peaks must agree within 64 MiB (a 300-pebble
// bench holds some 8 MB; tolerance for what a sanitizer's allocator adds). With ru_maxrss the second
// is the ballast's and the test fails. Spawned directly, not through run_pebbledem: its shell
// forks a fresh process for the command, which carries only the shell's own peak and hides the bug.
TEST(BenchCli, ThePeakMemoryReportedIsTheRunsOwnNotThatOfTheProcessThatStartedIt) {
  const fs::path dir = fs::temp_directory_path() / "pebbledem_bench_cli_peak_rss";
  write_small_bed(dir);
  const fs::path packing = shipped_packing();
  const auto peak_rss = [&](const std::string& name) {
    const fs::path json = dir / (name + ".json");
    const std::string args[] = {PEBBLEDEM_BINARY, "bench", (dir / "bed.toml").string(), "--packing", packing.string(), "--cache",
                                (dir / "cache").string(), "--preload-Pa", "0", "--threads", "1", "--steps", "20", "--warmup", "0",
                                "--repeats", "1", "--quiet", "--json", json.string()};
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&files, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int spawned = posix_spawn(&pid, PEBBLEDEM_BINARY, &files, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&files);
    EXPECT_EQ(spawned, 0);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    return nlohmann::json::parse(slurp(json))["peak_rss_bytes"].get<double>();
  };
  const double before = peak_rss("before");
  constexpr std::size_t kBallast = std::size_t{256} << 20;
  std::vector<char> ballast(kBallast);
  volatile char* page = ballast.data();  // written through volatile: every page resident, none optimised away
  for (std::size_t k = 0; k < kBallast; k += 4096) page[k] = 1;
  const double after = peak_rss("after");
  EXPECT_GT(before, 4e6);
  EXPECT_NEAR(after, before, 64.0 * (1 << 20)) << "ballast " << kBallast << " B";
  fs::remove_all(dir);
}

}  // namespace cli_bench_cli_test
}  // namespace
