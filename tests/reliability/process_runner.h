#pragma once
// Runs the built pebbledem binary as a child process (fork/exec, no shell) so that a test can
// signal it at a chosen moment; plus the small bed every reliability test runs: the shipped
// 300-pebble packing loaded to 1 MPa, about 36,000 steps, 2-3 s on one thread.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../scratch_registry.h"

namespace pebbledem::reliability {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Child {
  pid_t pid = -1;
  fs::path log;
};

// Starts `pebbledem args...` with OMP_NUM_THREADS=threads, stdout and stderr to `log`.
inline Child spawn(const std::vector<std::string>& args, const fs::path& log, int threads = 1) {
  Child c;
  c.log = log;
  c.pid = ::fork();
  if (c.pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2), ::close(fd);
    ::setenv("OMP_NUM_THREADS", std::to_string(threads).c_str(), 1);
    std::vector<char*> argv;
    std::string binary = PEBBLEDEM_BINARY;
    argv.push_back(binary.data());
    std::vector<std::string> copy(args);
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  return c;
}

// Waits for the child; returns its exit status, or 128 + signal when a signal ended it.
inline int wait_for(const Child& c) {
  int raw = 0;
  ::waitpid(c.pid, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : -1;
}

// True once the child has exited (reaps it and stores its status).
inline bool exited(const Child& c, int& status) {
  int raw = 0;
  if (::waitpid(c.pid, &raw, WNOHANG) != c.pid) return false;
  status = WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : -1;
  return true;
}

// Runs to completion; returns the exit status.
inline int run(const std::vector<std::string>& args, const fs::path& log, int threads = 1) {
  return wait_for(spawn(args, log, threads));
}

// The small bed's config (the packing comes from tests/reliability/data). A faster platen gives
// a shorter run (0.25 m/s: 7,000 steps), for runs on two threads of a shared machine, where every
// parallel loop's fork and join may wait for a time slice.
inline std::string small_bed_config(double platen_velocity_m_s = 0.05) {
  return "[bed]\nn_pebbles = 300\nhalf_width_x_mm = 1.25\nhalf_width_y_mm = 1.0\n"
         "[load]\nmax_stress_MPa = 1\nplaten_velocity_m_s = " + std::to_string(platen_velocity_m_s) + "\n"
         "[output]\nstress_rows = 60\nvtu_snapshots = 2\n";
}

inline fs::path small_bed_packing() {
  return fs::path(PEBBLEDEM_SOURCE_DIR) / "tests" / "reliability" / "data" / "bed300_packing.csv";
}

inline fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("pebbledem_reliability_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  test_support::ScratchRegistry::remove_at_exit(dir);  // also when the test fails half-way
  return dir;
}

// The outputs a resumed run must reproduce byte for byte: all but summary.json (wall times, date)
// and the rendered plot with its gnuplot script (which names the folder). Returns the names that differ (or are missing) in `other`.
inline std::vector<std::string> differing_outputs(const fs::path& reference, const fs::path& other, std::size_t* compared = nullptr) {
  std::vector<std::string> differ;
  std::size_t count = 0;
  for (const auto& entry : fs::directory_iterator(reference)) {
    const std::string name = entry.path().filename().string();
    if (name == "summary.json" || name == "stress_strain.png" || name == "stress_strain.png.gp") continue;
    ++count;
    if (!fs::exists(other / name) || slurp(entry.path()) != slurp(other / name)) differ.push_back(name);
  }
  for (const auto& entry : fs::directory_iterator(other)) {
    const std::string name = entry.path().filename().string();
    if (!fs::exists(reference / name)) differ.push_back(name + " (extra)");
  }
  if (compared) *compared = count;
  return differ;
}

}  // namespace pebbledem::reliability
