#include "cli/run_support.h"

#include <omp.h>

#include <chrono>
#include <ctime>

#include "io/config_reader.h"
#include "io/packing_csv.h"

namespace pebbledem::cli {

void add_common_run_options(CLI::App& command, CommonRunOptions& o) {
  command.add_option("config", o.config_path, "Run configuration (TOML); see docs/config.md")->required()->check(CLI::ExistingFile);
  command.add_option("--out", o.out_dir, "Results folder (refused if it exists and is not empty, unless --force)")->required();
  command.add_flag("--force", o.force, "Write into an existing, non-empty results folder");
  command.add_flag("--quiet,-q", o.quiet, "No progress on stderr");
  command.add_option("--threads", o.threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores); results do not depend on it")
      ->check(CLI::Range(1, 1024));
}

int apply_threads(const CommonRunOptions& o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  return omp_get_max_threads();
}

nlohmann::json provenance(const scenario::RunConfig& config, int threads) {
  nlohmann::json j;
  j["pebbledem_version"] = PEBBLEDEM_VERSION;
  j["config_file"] = config.source;
  j["config"] = io::describe_config(config);
  j["seed"] = config.pack.seed;
  j["threads"] = threads;
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  j["date_utc"] = stamp;
  return j;
}

dem::ParticleStore load_packing(const std::filesystem::path& path, const scenario::RunConfig& config) {
  const auto packing = io::read_packing_csv(path, io::packing_defaults(config));
  dem::ParticleStore store;
  io::add_to_store(packing, store);
  return store;
}

}  // namespace pebbledem::cli
