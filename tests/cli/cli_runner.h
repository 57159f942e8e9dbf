#pragma once
// Runs the built pebbledem binary from a test, capturing exit status, stdout and stderr.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace pebbledem::cli_test {

struct CommandResult {
  int status = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `args` are appended to the binary's path as shell words; output files live in `scratch`.
inline CommandResult run_pebbledem(const std::filesystem::path& scratch, const std::string& args, int threads = 2) {
  const auto out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  std::string command = "OMP_NUM_THREADS=" + std::to_string(threads) + " '";
  command += PEBBLEDEM_BINARY;
  command += "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int raw = std::system(command.c_str());
  CommandResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace pebbledem::cli_test
