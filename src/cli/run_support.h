#pragma once
// Shared pieces of the simulation subcommands (pack, run, study, bench, scale): thread count,
// provenance for summary.json, loading a packing file into the engine's store, tiling it, the
// config of a resumed run, and the process's CPU time and peak memory.
#include <filesystem>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dem/particles.h"
#include "io/checkpoint.h"
#include "scenario/config.h"

namespace pebbledem::cli {

struct CommonRunOptions {
  std::string config_path;
  std::string out_dir;
  bool force = false;
  bool quiet = false;
  int threads = 0;  // 0: OpenMP's default (OMP_NUM_THREADS or all cores); 1 a rank with --ranks
  int ranks = 0;    // > 1: the bed split between this many thread ranks (parallel/communicator.h)
};

void add_common_run_options(CLI::App& command, CommonRunOptions& options);
// Applies --threads and returns the thread count in use (of this rank: a thread rank runs one
// OpenMP thread unless --threads says otherwise).
int apply_threads(const CommonRunOptions& options);
// `body` on `ranks` thread ranks of this process when ranks > 1 (the split run without mpirun),
// else `body` as it is. Refused under mpirun: one kind of rank at a time.
int run_on_ranks(int ranks, const std::function<int()>& body);
// A 64-bit hash (FNV-1a) of every pebble's position, velocity, spin and force, in id order: equal
// for two states with the same bits whatever their memory order (a serial run's and a gathered split one's).
std::uint64_t state_checksum(const dem::ParticleStore& s);
// This rank's CPU time [s]: the process's, or the calling thread's for a thread rank.
double rank_cpu_s();
// version, command line, config (effective, SI), seed, threads, date.
nlohmann::json provenance(const scenario::RunConfig& config, int threads);
// Reads a packing CSV with the config's material as defaults for missing columns.
dem::ParticleStore load_packing(const std::filesystem::path& path, const scenario::RunConfig& config);
// The packing repeated nx x ny times in x and y: copy (a, b) shifted by ((2a + 1 - nx) hx,
// (2b + 1 - ny) hy), ids offset per copy. The x walls of the copies become seams at least 2 R wide
// (no overlaps); y stays periodic. For the scaling benchmarks (`bench --tile`, `scale --tile`).
dem::ParticleStore tile_packing(const dem::ParticleStore& s, int nx, int ny, double hx, double hy);
// The config a resumed run continues with: `config_path` if given (checked against the
// checkpoint's), else the checkpoint's own (checked against its hash). `path` names the checkpoint
// in errors. A checkpoint of the other command (`pack` for `run`, or the reverse) is refused.
scenario::RunConfig resumed_config(const io::Checkpoint& checkpoint, const std::string& config_path, const std::string& path,
                                   bool packing = false);
// SIGINT and SIGTERM set a flag while a scope of this lives (a checkpoint, then a clean exit);
// the default handlers come back with its end.
class StopSignalScope {
 public:
  StopSignalScope();
  ~StopSignalScope();
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;
  int received() const;  // the signal caught, 0 if none
};
// A split run looks at stop signals and the wall clock every so many steps, agreed by all ranks
// (a signal reaches them at different steps; rank 0's clock decides).
inline constexpr std::uint64_t kAgreeEvery = 64;

// CPU time of the whole process [s] and its peak resident memory so far [bytes] (its own since
// exec, not the peak of the process that started it).
double process_cpu_s();
double peak_rss_bytes();

}  // namespace pebbledem::cli
