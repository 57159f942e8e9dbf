#include "cli/run_support.h"

#include <omp.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <csignal>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "common/error.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "parallel/communicator.h"
#include "parallel/halo_exchange.h"
#include "parallel/mpi_session.h"

namespace pebbledem::cli {

void add_common_run_options(CLI::App& command, CommonRunOptions& o) {
  command.add_option("config", o.config_path, "Run configuration (TOML); see docs/config.md")->required()->check(CLI::ExistingFile);
  command.add_option("--out", o.out_dir, "Results folder (refused if it exists and is not empty, unless --force)")->required();
  command.add_flag("--force", o.force, "Write into an existing, non-empty results folder");
  command.add_flag("--quiet,-q", o.quiet, "No progress on stderr");
  command.add_option("--threads", o.threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores); results do not depend on it")
      ->check(CLI::Range(1, 1024));
  command.add_option("--ranks", o.ranks,
                     "Split the bed between N sub-domains, each run by a thread of this process (the decomposition of an MPI "
                     "run, without mpirun; one OpenMP thread each unless --threads); results do not depend on it")
      ->check(CLI::Range(1, 1024));
}

int apply_threads(const CommonRunOptions& o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  else if (parallel::in_thread_ranks()) omp_set_num_threads(1);  // the ranks already take the cores
  return omp_get_max_threads();
}

int run_on_ranks(int ranks, const std::function<int()>& body) {
  if (ranks <= 1 || parallel::in_thread_ranks()) return body();
  if (parallel::world_size() > 1)
    throw InputError(fmt::format("--ranks {}: this process is already one of {} MPI ranks; give either mpirun -np N or --ranks N",
                                 ranks, parallel::world_size()));
  return parallel::run_as_thread_ranks(ranks, body);
}

std::uint64_t state_checksum(const dem::ParticleStore& s) {
  std::vector<std::size_t> by_id(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) by_id[i] = i;
  std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return s.id[a] < s.id[b]; });
  std::uint64_t h = 1469598103934665603ull;  // the seed of the checksums in docs/performance.md
  for (std::size_t i : by_id)
    for (const auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz, &s.fx, &s.fy, &s.fz})
      h = io::fnv1a(std::string_view(reinterpret_cast<const char*>(&(*v)[i]), sizeof(double)), h);
  return h;
}

double rank_cpu_s() {
  return parallel::in_thread_ranks() ? parallel::thread_cpu_s() : process_cpu_s();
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

dem::ParticleStore tile_packing(const dem::ParticleStore& s, int nx, int ny, double hx, double hy) {
  if (nx == 1 && ny == 1) return s;
  dem::ParticleStore out;
  const std::size_t n = s.size();
  out.reserve(n * static_cast<std::size_t>(nx * ny));
  std::uint32_t max_id = 0;
  for (auto id : s.id) max_id = std::max(max_id, id);
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b)
      for (std::size_t i = 0; i < n; ++i) {
        const double shift_x = (2.0 * a + 1.0 - nx) * hx, shift_y = (2.0 * b + 1.0 - ny) * hy;
        const std::size_t k = out.add({s.x[i] + shift_x, s.y[i] + shift_y, s.z[i]}, s.radius[i], s.density[i],
                                      s.youngs_modulus[i], s.poisson_ratio[i], s.crush_energy[i]);
        out.id[k] = static_cast<std::uint32_t>(static_cast<std::size_t>(a * ny + b) * (max_id + 1u) + s.id[i]);
        out.vx[k] = s.vx[i], out.vy[k] = s.vy[i], out.vz[k] = s.vz[i];
        out.wx[k] = s.wx[i], out.wy[k] = s.wy[i], out.wz[k] = s.wz[i];
      }
  return out;
}

scenario::RunConfig resumed_config(const io::Checkpoint& checkpoint, const std::string& config_path, const std::string& path,
                                   bool packing) {
  if (checkpoint.is_packing != packing)
    throw InputError(fmt::format("{}: a checkpoint of pebbledem {}: resume it with pebbledem {} --resume DIR", path,
                                 checkpoint.is_packing ? "pack" : "run", checkpoint.is_packing ? "pack" : "run"));
  if (!config_path.empty()) {
    scenario::RunConfig config = io::read_config(config_path);
    io::check_checkpoint_matches(checkpoint, config, path);
    return config;
  }
  scenario::RunConfig config = io::parse_config(checkpoint.config_text, path + " (its config)");
  if (io::config_hash(config) != checkpoint.config_hash) throw InputError(path + ": its config does not match its hash");
  return config;
}

namespace {
volatile std::sig_atomic_t caught_stop_signal = 0;
extern "C" void on_stop_signal_caught(int sig) { caught_stop_signal = sig; }
}  // namespace

StopSignalScope::StopSignalScope() {
  caught_stop_signal = 0;
  std::signal(SIGINT, on_stop_signal_caught);
  std::signal(SIGTERM, on_stop_signal_caught);
}
StopSignalScope::~StopSignalScope() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}
int StopSignalScope::received() const { return static_cast<int>(caught_stop_signal); }

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double peak_rss_bytes() {
  // This process image's high-water mark (VmHWM), not getrusage's ru_maxrss: Linux carries
  // ru_maxrss across exec, so a run started straight from a large process (Python's subprocess,
  // posix_spawn) reported that process's peak: 314 MiB for a 300-pebble run started from a Python
  // holding 300 MiB.
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) * 1024.0;  // "VmHWM:  1234 kB"
  rusage usage{};  // no /proc: the best there is
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;  // Linux: KiB
}

}  // namespace pebbledem::cli
