// `mpirun -np 2 pebbledem run` end to end (docs/validation.md, cases M4-M8), and the same on thread
// ranks, `pebbledem run --ranks 2` (case M10: the executable test_ranks_cli, built from this file
// with PEBBLEDEM_SPLIT_BY_THREADS): the shipped 300-pebble
// bed loaded to 1 MPa and back. A fresh run starts distributed: each rank makes a store of its
// block of the packing's rows only, and the split sends every pebble to its rank. Tolerance: none. stress_strain.csv (the whole stress-strain
// curve), contacts_at_peak.csv and particles.csv of the 2-rank run must be the serial run's bytes,
// and so must those of runs interrupted on one rank count and resumed on the other. A split that
// perturbed a single force in its last bit would change the curve's printed digits within the
// cycle (the bed is chaotic), and a checkpoint that lost a spring or a pebble would too.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace mpi_cli_mpi_cli_test {

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Starts `program args...` with one OpenMP thread, output to `log`.
pid_t spawn(const std::string& program, const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2), ::close(fd);
    ::setenv("OMP_NUM_THREADS", "1", 1);
    ::setenv("OMP_WAIT_POLICY", "passive", 1);
    ::setenv("OMPI_MCA_mpi_yield_when_idle", "1", 1);
    std::vector<std::string> copy{program};
    copy.insert(copy.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execvp(program.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_for(pid_t pid) {
  int raw = 0;
  ::waitpid(pid, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : -1;
}

#if PEBBLEDEM_SPLIT_BY_THREADS
// Thread ranks: one process, `--ranks N`.
constexpr const char* kRanksKey = "\"thread_ranks\": ";
pid_t spawn_ranks(int ranks, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> a = args;
  if (ranks > 1) a.insert(a.end(), {"--ranks", std::to_string(ranks)});
  return spawn(PEBBLEDEM_BINARY, a, log);
}
#else
constexpr const char* kRanksKey = "\"mpi_ranks\": ";
pid_t spawn_ranks(int ranks, const std::vector<std::string>& args, const fs::path& log) {
  if (ranks == 1) return spawn(PEBBLEDEM_BINARY, args, log);
  std::vector<std::string> a{"-np", std::to_string(ranks), "--oversubscribe", "--allow-run-as-root", PEBBLEDEM_BINARY};
  a.insert(a.end(), args.begin(), args.end());
  return spawn(PEBBLEDEM_MPIEXEC, a, log);
}
#endif

int run(int ranks, const std::vector<std::string>& args, const fs::path& log) { return wait_for(spawn_ranks(ranks, args, log)); }

#if !PEBBLEDEM_SPLIT_BY_THREADS
// The pids of a process's children (the ranks under mpirun).
std::vector<pid_t> children(pid_t pid) {
  std::vector<pid_t> out;
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  for (pid_t c; in >> c;) out.push_back(c);
  return out;
}
#endif

std::string config(double platen_velocity) {
  return "[bed]\nn_pebbles = 300\nhalf_width_x_mm = 1.25\nhalf_width_y_mm = 1.0\n[load]\nmax_stress_MPa = 1\n"
         "platen_velocity_m_s = " + std::to_string(platen_velocity) + "\n[output]\nstress_rows = 60\nvtu_snapshots = 2\n";
}

const fs::path packing = fs::path(PEBBLEDEM_SOURCE_DIR) / "tests" / "reliability" / "data" / "bed300_packing.csv";

class MpiCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = fs::temp_directory_path() / ("pebbledem_mpi_cli_" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
    std::ofstream(scratch_ / "bed.toml") << config(0.25);
    ASSERT_EQ(run(1, args("serial"), scratch_ / "serial.log"), 0) << slurp(scratch_ / "serial.log");
  }
  static void TearDownTestSuite() { fs::remove_all(scratch_); }
  static std::vector<std::string> args(const std::string& out) {
    return {"run", (scratch_ / "bed.toml").string(), "--packing", packing.string(), "--out", (scratch_ / out).string(), "--quiet"};
  }
  // The outputs that must be byte-identical to the serial run's.
  static void expect_serial_outputs(const fs::path& dir) {
    for (const char* name : {"stress_strain.csv", "contacts_at_peak.csv", "particles.csv"}) {
      ASSERT_TRUE(fs::exists(dir / name)) << name;
      EXPECT_TRUE(slurp(dir / name) == slurp(scratch_ / "serial" / name)) << name << " differs from the serial run's";
    }
  }
  // Interrupts a run with SIGTERM to its ranks once it has written a checkpoint; true if it
  // stopped with the checkpoint in place.
  static bool interrupt_after_checkpoint(int ranks, const std::string& out) {
    auto a = args(out);
    a.insert(a.end(), {"--checkpoint-every-steps", "1000"});
    return interrupt_after_checkpoint(ranks, out, a) && !fs::exists(scratch_ / out / "stress_strain.csv");
  }
  static bool interrupt_after_checkpoint(int ranks, const std::string& out, const std::vector<std::string>& a) {
    const fs::path log = scratch_ / (out + ".log");
    const pid_t pid = spawn_ranks(ranks, a, log);
    for (int i = 0; i < 6000 && !fs::exists(scratch_ / out / "checkpoint.bin"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
#if PEBBLEDEM_SPLIT_BY_THREADS
    const std::vector<pid_t> targets{pid};  // thread ranks are one process
#else
    const std::vector<pid_t> targets = ranks == 1 ? std::vector<pid_t>{pid} : children(pid);  // mpirun's ranks are its children
#endif
    for (pid_t t : targets) ::kill(t, SIGTERM);
    const int status = wait_for(pid);
    std::printf("[ measured ] %d-rank %s stopped by SIGTERM with status %d after its first checkpoint\n", ranks, a[0].c_str(), status);
    return fs::exists(scratch_ / out / "checkpoint.bin") && status == 128 + SIGTERM;
  }
  static fs::path scratch_;
};
fs::path MpiCli::scratch_;

}  // namespace

TEST_F(MpiCli, TwoRanksWriteTheSerialRunsOutputs) {
  ASSERT_EQ(run(2, args("two"), scratch_ / "two.log"), 0) << slurp(scratch_ / "two.log");
  expect_serial_outputs(scratch_ / "two");
  const std::string summary = slurp(scratch_ / "two" / "summary.json");
  EXPECT_NE(summary.find(std::string(kRanksKey) + "2"), std::string::npos) << summary;
  // Snapshots: a .pvtu per snapshot over one piece per rank, the pieces holding the 300 pebbles.
  const std::string pvd = slurp(scratch_ / "two" / "particles.pvd");
  EXPECT_NE(pvd.find("particles_0001.pvtu"), std::string::npos) << pvd;
  const std::regex points("NumberOfPoints=\"([0-9]+)\"");
  std::size_t pebbles = 0;
  for (int r = 0; r < 2; ++r) {
    const std::string piece = slurp(scratch_ / "two" / ("particles_0001_000" + std::to_string(r) + ".vtu"));
    std::smatch m;
    ASSERT_TRUE(std::regex_search(piece, m, points)) << "piece " << r;
    EXPECT_GT(std::stoul(m[1]), 50u) << "rank " << r << " holds too few pebbles: the split is unbalanced";
    pebbles += std::stoul(m[1]);
  }
  EXPECT_EQ(pebbles, 300u);
  const std::string pvtu = slurp(scratch_ / "two" / "particles_0001.pvtu");
  EXPECT_NE(pvtu.find("particles_0001_0001.vtu"), std::string::npos);
  // Progress and results from rank 0 only: the result lines once.
  const std::string log = slurp(scratch_ / "two.log");
  EXPECT_EQ(log.find("bed height at seating"), log.rfind("bed height at seating")) << log;
}

// The periodic y axis split instead of z ([parallel] grid_y = 2, case M7): the two halves are
// neighbours across the cut and across the wrap, pebbles migrate through the periodic faces; the
// outputs are still the serial run's bytes.
TEST_F(MpiCli, SplittingThePeriodicAxisWritesTheSerialRunsOutputs) {
  std::ofstream(scratch_ / "bed_y.toml") << config(0.25) << "[parallel]\ngrid_y = 2\n";
  auto a = args("periodic");
  a[1] = (scratch_ / "bed_y.toml").string();
  ASSERT_EQ(run(2, a, scratch_ / "periodic.log"), 0) << slurp(scratch_ / "periodic.log");
  expect_serial_outputs(scratch_ / "periodic");
  const std::string summary = slurp(scratch_ / "periodic" / "summary.json");
  EXPECT_NE(summary.find("1 x 2 x 1 sub-domains"), std::string::npos) << summary;
}

// Both periodic axes split (x made periodic too, `[parallel] grid_x = 2, grid_y = 2`) on 4 ranks,
// oversubscribed: every rank's neighbours along x and along y are one rank on both sides, corners
// cross both wraps. The outputs are the serial run's of the same bed.
TEST_F(MpiCli, SplittingBothPeriodicAxesOnFourRanksWritesTheSerialRunsOutputs) {
  const std::string bed = "[bed]\nn_pebbles = 300\nhalf_width_x_mm = 1.25\nhalf_width_y_mm = 1.0\nperiodic_x = true\n"
                          "[load]\nmax_stress_MPa = 1\nplaten_velocity_m_s = 0.25\n[output]\nstress_rows = 60\nvtu_snapshots = 0\n";
  std::ofstream(scratch_ / "bed_xy.toml") << bed << "[parallel]\ngrid_x = 2\ngrid_y = 2\n";
  const auto xy_args = [&](const std::string& out) {
    return std::vector<std::string>{"run", (scratch_ / "bed_xy.toml").string(), "--packing", packing.string(),
                                    "--out", (scratch_ / out).string(), "--quiet"};
  };
  ASSERT_EQ(run(1, xy_args("xy1"), scratch_ / "xy1.log"), 0) << slurp(scratch_ / "xy1.log");
  ASSERT_EQ(run(4, xy_args("xy4"), scratch_ / "xy4.log"), 0) << slurp(scratch_ / "xy4.log");
  for (const char* name : {"stress_strain.csv", "contacts_at_peak.csv", "particles.csv"})
    EXPECT_TRUE(slurp(scratch_ / "xy4" / name) == slurp(scratch_ / "xy1" / name)) << name << " differs from the serial run's";
  const std::string summary = slurp(scratch_ / "xy4" / "summary.json");
  EXPECT_NE(summary.find("2 x 2 x 1 sub-domains, x cuts at"), std::string::npos) << summary;
}

// `mpirun -np 2 pebbledem pack` and `mpirun -np 2 pebbledem run` without a packing (case M8): the
// compaction packing of a 300-pebble bed (random insertion, y shrinking, relaxation under the lid,
// settling under gravity: 216,942 steps) split between the ranks along x or z, every lid and
// kinetic-energy decision on exactly reduced values; the run then starts from the bed gathered on
// rank 0 alone, which the split scatters (the distributed start with one rank holding all of it).
// packing.csv and the run's outputs must be the serial ones' bytes; a grid that splits the
// shrinking y is refused.
TEST_F(MpiCli, PackingOnTwoRanksWritesTheSerialPackingAndRun) {
  std::ofstream(scratch_ / "pack.toml") << "[bed]\nn_pebbles = 300\nhalf_width_x_mm = 1.675\nhalf_width_y_mm = 1.256\n"
                                        << "[load]\nmax_stress_MPa = 1\nplaten_velocity_m_s = 0.25\n[output]\nstress_rows = 60\n";
  const auto command = [&](const char* verb, const std::string& out, const std::string& config) {
    return std::vector<std::string>{verb, (scratch_ / config).string(), "--out", (scratch_ / out).string(), "--quiet"};
  };
  ASSERT_EQ(run(1, command("run", "packrun1", "pack.toml"), scratch_ / "packrun1.log"), 0) << slurp(scratch_ / "packrun1.log");
  ASSERT_EQ(run(2, command("pack", "pack2", "pack.toml"), scratch_ / "pack2.log"), 0) << slurp(scratch_ / "pack2.log");
  ASSERT_EQ(run(2, command("run", "packrun2", "pack.toml"), scratch_ / "packrun2.log"), 0) << slurp(scratch_ / "packrun2.log");
  const std::string serial = slurp(scratch_ / "packrun1" / "packing.csv");
  EXPECT_GT(serial.size(), 10000u);
  EXPECT_TRUE(slurp(scratch_ / "pack2" / "packing.csv") == serial) << "the 2-rank packing differs from the serial one";
  EXPECT_TRUE(slurp(scratch_ / "packrun2" / "packing.csv") == serial) << "the 2-rank run's packing differs";
  for (const char* name : {"stress_strain.csv", "contacts_at_peak.csv", "particles.csv"})
    EXPECT_TRUE(slurp(scratch_ / "packrun2" / name) == slurp(scratch_ / "packrun1" / name)) << name << " differs from the serial run's";
  const std::string summary = slurp(scratch_ / "pack2" / "packing_summary.json");
  EXPECT_NE(summary.find(std::string(kRanksKey) + "2"), std::string::npos) << summary;
  EXPECT_NE(summary.find("sub-domains, "), std::string::npos) << "no split recorded: " << summary;
  std::ofstream(scratch_ / "pack_y.toml") << slurp(scratch_ / "pack.toml") << "[parallel]\ngrid_y = 2\n";
  EXPECT_EQ(run(2, command("pack", "pack_y", "pack_y.toml"), scratch_ / "pack_y.log"), 2);
  EXPECT_NE(slurp(scratch_ / "pack_y.log").find("[parallel] grid_x/grid_y/grid_z = 0/2/0"), std::string::npos) << slurp(scratch_ / "pack_y.log");
}

// A packing interrupted on two ranks (SIGTERM after its first checkpoint, gathered on rank 0)
// resumes on one rank and on two, and either way writes the serial packing's bytes; with the
// large-bed settings (local damping, the affine reference of the compaction), which so run split
// with the serial bits too.
TEST_F(MpiCli, PackingCheckpointOnTwoRanksResumesOnOneAndOnTwo) {
  std::ofstream(scratch_ / "pack_ck.toml") << "[bed]\nn_pebbles = 300\nhalf_width_x_mm = 1.25\nhalf_width_y_mm = 1.0\n"
                                           << "[pack]\ncompaction_time_ms = 0.5\nmax_relaxation_time_ms = 5\n"
                                           << "local_damping = 0.7\naffine_neighbor_reference = true\n";
  const auto pack = [&](const std::string& out) {
    return std::vector<std::string>{"pack", (scratch_ / "pack_ck.toml").string(), "--out", (scratch_ / out).string(), "--quiet",
                                    "--checkpoint-every-steps", "20000"};
  };
  ASSERT_EQ(run(1, pack("pack_ck1"), scratch_ / "pack_ck1.log"), 0) << slurp(scratch_ / "pack_ck1.log");
  const std::string serial = slurp(scratch_ / "pack_ck1" / "packing.csv");
  ASSERT_GT(serial.size(), 10000u);
  for (int resume_ranks : {1, 2}) {
    const std::string out = "pack_ck2_" + std::to_string(resume_ranks);
    ASSERT_TRUE(interrupt_after_checkpoint(2, out, pack(out))) << slurp(scratch_ / (out + ".log"));
    ASSERT_FALSE(fs::exists(scratch_ / out / "packing.csv"));
    const fs::path log = scratch_ / (out + "_resume.log");
    ASSERT_EQ(run(resume_ranks, {"pack", "--resume", (scratch_ / out).string(), "--quiet"}, log), 0) << slurp(log);
    EXPECT_TRUE(slurp(scratch_ / out / "packing.csv") == serial) << "resumed on " << resume_ranks << " ranks: differs from the serial packing";
    EXPECT_FALSE(fs::exists(scratch_ / out / "checkpoint.bin"));
  }
}

TEST_F(MpiCli, CheckpointOnTwoRanksResumesOnOne) {
  ASSERT_TRUE(interrupt_after_checkpoint(2, "two_then_one")) << slurp(scratch_ / "two_then_one.log");
  ASSERT_EQ(run(1, {"run", "--resume", (scratch_ / "two_then_one").string(), "--quiet"}, scratch_ / "resume1.log"), 0)
      << slurp(scratch_ / "resume1.log");
  expect_serial_outputs(scratch_ / "two_then_one");
}

// A gathered checkpoint resumed on as many ranks: every rank takes a block of it and the split
// sends the pebbles home, with their springs (the distributed resume).
TEST_F(MpiCli, CheckpointOnTwoRanksResumesOnTwo) {
  ASSERT_TRUE(interrupt_after_checkpoint(2, "two_then_two")) << slurp(scratch_ / "two_then_two.log");
  ASSERT_EQ(run(2, {"run", "--resume", (scratch_ / "two_then_two").string(), "--quiet"}, scratch_ / "resume22.log"), 0)
      << slurp(scratch_ / "resume22.log");
  expect_serial_outputs(scratch_ / "two_then_two");
}

TEST_F(MpiCli, CheckpointOnOneRankResumesOnTwo) {
  ASSERT_TRUE(interrupt_after_checkpoint(1, "one_then_two")) << slurp(scratch_ / "one_then_two.log");
  ASSERT_EQ(run(2, {"run", "--resume", (scratch_ / "one_then_two").string(), "--quiet"}, scratch_ / "resume2.log"), 0)
      << slurp(scratch_ / "resume2.log");
  expect_serial_outputs(scratch_ / "one_then_two");
}

// The shipped packing with every pebble's crush energy W scaled by `factor`.
static fs::path weakened_packing(const fs::path& dir, double factor) {
  std::ifstream in(packing);
  const fs::path out_path = dir / "weak_packing.csv";
  std::ofstream out(out_path);
  std::string line;
  std::getline(in, line);
  out << line << '\n';
  std::size_t column = 0;
  for (std::size_t at = 0; line.compare(at, 15, "crush_energy_J,") != 0; at = line.find(',', at) + 1) ++column;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    char scaled[32];
    std::snprintf(scaled, sizeof scaled, "%.17g", std::stod(cells.at(column)) * factor);
    cells[column] = scaled;
    for (std::size_t c = 0; c < cells.size(); ++c) out << (c ? "," : "") << cells[c];
    out << '\n';
  }
  return out_path;
}

// Crushing during loading on two ranks: weak pebbles (the packing's W x 0.025: 23 of the 300 crush
// before 1 MPa when removed, 40 when softened) are removed or softened by the rank that owns them,
// and every rank learns which.
// The curve (its crushed_fraction column too), the contacts at peak and the pebbles must be the
// serial run's bytes, and pebbles must have crushed (or the case proves nothing).
TEST_F(MpiCli, CrushingDuringLoadingOnTwoRanksMatchesTheSerialRun) {
  const fs::path weak = weakened_packing(scratch_, 0.025);
  for (const std::string response : {"remove", "soften"}) {
    const std::string name = "crush_" + response;
    std::ofstream(scratch_ / (name + ".toml")) << config(0.25) << "[strength]\nduring_loading = \"" << response << "\"\n";
    const auto crush_args = [&](const std::string& out) {
      return std::vector<std::string>{"run", (scratch_ / (name + ".toml")).string(), "--packing", weak.string(),
                                      "--out", (scratch_ / out).string(), "--quiet"};
    };
    ASSERT_EQ(run(1, crush_args(name + "_one"), scratch_ / (name + "_one.log")), 0) << slurp(scratch_ / (name + "_one.log"));
    ASSERT_EQ(run(2, crush_args(name + "_two"), scratch_ / (name + "_two.log")), 0) << slurp(scratch_ / (name + "_two.log"));
    for (const char* file : {"stress_strain.csv", "contacts_at_peak.csv", "particles.csv"})
      EXPECT_TRUE(slurp(scratch_ / (name + "_two") / file) == slurp(scratch_ / (name + "_one") / file))
          << response << ": " << file << " differs from the serial run's";
    std::smatch m;
    const std::string summary = slurp(scratch_ / (name + "_two") / "summary.json");
    ASSERT_TRUE(std::regex_search(summary, m, std::regex("\"crushed_during_loading\": ([0-9]+)"))) << summary;
    std::printf("[ measured ] %s: %s pebbles crushed during loading on 2 ranks\n", response.c_str(), m[1].str().c_str());
    EXPECT_GT(std::stoul(m[1]), 0u) << response;
  }
}

TEST_F(MpiCli, AnInputErrorIsReportedOnceAndStopsEveryRank) {
  std::ofstream(scratch_ / "bad.toml") << "[bed]\nn_pebbles = 300\n[parallel]\nmax_imbalance = 0.5\n";
  const int status = run(2, {"run", (scratch_ / "bad.toml").string(), "--packing", packing.string(), "--out",
                             (scratch_ / "bad").string()}, scratch_ / "bad.log");
  const std::string log = slurp(scratch_ / "bad.log");
  EXPECT_NE(status, 0);
  EXPECT_NE(log.find("max_imbalance"), std::string::npos) << log;
  EXPECT_EQ(log.find("error:"), log.rfind("error:")) << "the error is printed by every rank:\n" << log;
}

}  // namespace mpi_cli_mpi_cli_test
}  // namespace
