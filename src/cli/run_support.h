#pragma once
// Shared pieces of the simulation subcommands (pack, run, study): thread count, provenance for
// summary.json, and loading a packing file into the engine's store.
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dem/particles.h"
#include "scenario/config.h"

namespace pebbledem::cli {

struct CommonRunOptions {
  std::string config_path;
  std::string out_dir;
  bool force = false;
  bool quiet = false;
  int threads = 0;  // 0: OpenMP's default (OMP_NUM_THREADS or all cores)
};

void add_common_run_options(CLI::App& command, CommonRunOptions& options);
// Applies --threads and returns the thread count in use.
int apply_threads(const CommonRunOptions& options);
// version, command line, config (effective, SI), seed, threads, date.
nlohmann::json provenance(const scenario::RunConfig& config, int threads);
// Reads a packing CSV with the config's material as defaults for missing columns.
dem::ParticleStore load_packing(const std::filesystem::path& path, const scenario::RunConfig& config);

}  // namespace pebbledem::cli
