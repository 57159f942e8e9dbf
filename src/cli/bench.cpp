// `pebbledem bench [CONFIG]`: the end-to-end benchmark of issue 5. The paper's bed (the config's,
// A.1 by default) is packed once and cached, then compressed for a fixed number of steps with the
// platen moving down, for each thread count, several times. Prints particle-steps per second
// (median of the repeats), the share of time per phase (neighbour search, forces, integration,
// output), peak memory (getrusage ru_maxrss and the engine's own arrays) per pebble, and a checksum
// of the final state in id order, which must be the same for every thread count. `--ranks 2` adds
// rows for the bed split between 2 thread ranks (`run --ranks`), checked against the same checksum.
//
// `--tile NX,NY` repeats the packing NX x NY times in x and y (the x walls moved out, the periodic
// y extent widened), for the scaling study: the same bed, wider, not taller.
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/bed_sample.h"
#include "cli/command_registry.h"
#include "cli/run_support.h"
#include "common/error.h"
#include "dem/pair_normal_force.h"
#include "io/atomic_file.h"
#include "io/checkpoint.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "cli/parallel_run.h"
#include "parallel/communicator.h"
#include "parallel/halo_exchange.h"
#include "parallel/mpi_session.h"
#include "parallel/state_transfer.h"
#include "scenario/bed_geometry.h"
#include "scenario/compression.h"
#include "scenario/packing.h"

namespace pebbledem::cli {
namespace {

struct BenchOptions {
  std::string config_path;
  std::string packing_path;
  std::string cache_dir = "results/bench-cache";
  std::string threads = "1,2";
  std::string ranks;  // thread-rank counts (parallel/communicator.h), one OpenMP thread each; none by default
  std::string tile = "1,1";
  std::string json_path;
  std::string trace_path;
  std::uint64_t steps = 2000;
  std::uint64_t warmup = 200;
  std::uint64_t sample_every = 500;
  std::uint64_t trace_every = 100;
  std::size_t time_blocks = 0;  // steps per time block (dem/time_blocks.h): 0 auto, as a run
  int repeats = 3;
  double preload_Pa = 3e6;
  double preload_hold_s = 2e-4;
  bool quiet = false;
};
BenchOptions bench_options;

std::vector<int> parse_int_list(const std::string& text, const char* what) {
  std::vector<int> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      const int v = std::stoi(item, &used);
      if (used != item.size() || v < 1) throw std::invalid_argument(item);
      values.push_back(v);
    } catch (const std::exception&) {
      throw InputError(fmt::format("{}: expected a comma-separated list of positive integers, got '{}'", what, text));
    }
  }
  if (values.empty()) throw InputError(fmt::format("{}: empty list", what));
  return values;
}

// FNV-1a (io::fnv1a) from the seed the bench has always used, so that the cache folders and the
// checksums recorded in docs/performance.md keep their values.
constexpr std::uint64_t kBenchHashSeed = 1469598103934665603ull;

double current_rss_bytes() {
  std::ifstream statm("/proc/self/statm");
  double pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return pages_resident * 4096.0;
}

// Packs the configured bed once per configuration (the key covers everything that shapes the
// packing) and keeps packing.csv in the cache folder.
std::filesystem::path cached_packing(const scenario::RunConfig& config) {
  // The key: the effective config's sections that shape the packing, and the time step keys of
  // [time]; other keys (loading, outputs, new guards, the skin) may change without repacking.
  std::string key_text;
  {
    std::stringstream in(io::describe_config(config));
    std::string line, section;
    while (std::getline(in, line)) {
      if (line.rfind('[', 0) == 0) section = line;
      const bool shaping = section == "[bed]" || section == "[material]" || section == "[modulus]" || section == "[contact]" ||
                           section == "[walls]" || section == "[pack]";
      // The Verlet skin is left out: it changes the cost of a run, not its physics.
      const bool time_key = section == "[time]" && (line.rfind("timestep", 0) == 0 || line.rfind("safety_factor", 0) == 0 ||
                                                    line.rfind("gravity", 0) == 0);
      if ((shaping || time_key || line == section) && line.rfind('#', 0) != 0) key_text += line + "\n";
    }
  }
  const std::uint64_t key = io::fnv1a(key_text, kBenchHashSeed);
  const std::filesystem::path dir = std::filesystem::path(bench_options.cache_dir) / fmt::format("pack-{:016x}", key);
  const std::filesystem::path csv = dir / "packing.csv";
  if (std::filesystem::exists(csv)) {
    if (!bench_options.quiet) std::cerr << "bench: cached packing " << csv.string() << "\n";
    return csv;
  }
  std::filesystem::create_directories(dir);
  if (!bench_options.quiet) std::cerr << "bench: no cached packing for this config; packing into " << dir.string() << " (minutes)\n";
  scenario::ProgressReporter progress("pack", bench_options.quiet);
  const auto packed = scenario::pack_bed(config, progress);
  io::write_packing_csv(csv, packed.particles);
  io::write_file_atomically(dir / "config.txt", key_text);
  if (!bench_options.quiet)
    std::cerr << fmt::format("bench: packed {} pebbles in {:.1f} s, bed height {:.4g} mm\n", packed.particles.size(),
                             packed.wall_time_s, packed.bed_height_m * 1e3);
  return csv;
}

// A bed under load: the packing compressed by the platen (servo mode, the config's platen speed)
// to `preload_Pa` and held briefly, then saved with the platen position, so that the timed steps
// run in the dense bed of the loading branch rather than the loose bed at seating. Cached beside
// the packing. The contact history is not saved (the packing format has none); the bench and the
// LIGGGHTS deck both start from the saved state with zero history.
struct StartState {
  std::filesystem::path csv;
  double platen_z_m = 0;  // 0: the platen on the highest pebble
};

struct NullObserver : scenario::CompressionObserver {};

StartState cached_preload(const scenario::RunConfig& config, const std::filesystem::path& packing_csv) {
  if (bench_options.preload_Pa <= 0) return {packing_csv, 0.0};
  const std::filesystem::path dir = packing_csv.parent_path();
  const std::string stem = fmt::format("preload-{:.0f}Pa-{}", bench_options.preload_Pa, packing_csv.stem().string());
  const std::filesystem::path csv = dir / (stem + ".csv"), meta = dir / (stem + ".txt");
  if (std::filesystem::exists(csv) && std::filesystem::exists(meta)) {
    std::ifstream in(meta);
    StartState st{csv, 0.0};
    in >> st.platen_z_m;
    if (in && st.platen_z_m > 0) {
      if (!bench_options.quiet) std::cerr << "bench: cached bed under load " << csv.string() << "\n";
      return st;
    }
  }
  if (!bench_options.quiet)
    std::cerr << fmt::format("bench: compressing the bed to {:.3g} MPa once (cached in {}; minutes)\n", bench_options.preload_Pa / 1e6,
                             csv.string());
  scenario::RunConfig c = config;
  c.load.mode = scenario::LoadMode::servo;
  c.load.servo_stress_Pa = bench_options.preload_Pa;
  c.load.hold_time_s = bench_options.preload_hold_s;
  c.output.vtu_snapshots = 0;
  auto setup = scenario::make_compression(c, load_packing(packing_csv, c));
  NullObserver observer;
  scenario::ProgressReporter progress("preload", bench_options.quiet);
  const auto result = scenario::run_compression(setup, c, observer, progress);
  const auto& sim = setup.simulation;
  const double z = scenario::platen_z(sim.walls()[static_cast<std::size_t>(setup.frame.platen)]);
  io::write_packing_csv(csv, sim.particles());
  io::write_file_atomically(meta, fmt::format("{:.17g}\n# platen z [m] after {} steps to {:.6g} Pa and a hold of {:.3g} s\n", z,
                                              result.steps, bench_options.preload_Pa, bench_options.preload_hold_s));
  if (!bench_options.quiet) std::cerr << fmt::format("bench: preloaded in {} steps, {:.1f} s\n", result.steps, result.wall_time_s);
  return {csv, z};
}

struct RunResult {
  int threads = 0;
  int ranks = 1;  // > 1: thread ranks of one OpenMP thread each
  double wall_s = 0;
  double cpu_s = 0;  // CPU time of the process (all threads) over the timed steps
  double neighbor_s = 0, forces_s = 0, integration_s = 0, output_s = 0;
  double particle_steps_per_s = 0;
  std::uint64_t rebuilds = 0;
  std::uint64_t block_steps = 0, blocks = 0;  // of the timed steps: those taken in time blocks
  std::size_t pair_candidates = 0, touching_pairs = 0, wall_candidates = 0;
  double platen_stress_Pa = 0;
  std::uint64_t checksum = 0;
  double engine_bytes = 0;
  double timestep_s = 0, skin_m = 0;
  std::string timestep_description;
};


// One timed run on this rank: the whole bed serially (OpenMP threads inside), or its sub-domain when
// called on each of several thread ranks (every rank holds the whole bed at the start and keeps
// its part, as `pebbledem scale` does); the rates and checksum then are the whole bed's.
RunResult run_once(const scenario::RunConfig& config, dem::ParticleStore packing, double platen_start_z, int threads,
                   std::ofstream* trace) {
  omp_set_num_threads(threads);
  auto setup = scenario::make_compression(config, std::move(packing));
  dem::Simulation& sim = setup.simulation;
  const auto& frame = setup.frame;
  dem::PlaneWall& platen = sim.walls()[static_cast<std::size_t>(frame.platen)];
  const std::size_t pebbles = sim.particles().size();
  if (platen_start_z > 0) {
    scenario::set_platen_z(platen, platen_start_z);  // the bed under load: the platen where the preload left it
    sim.invalidate_neighbors();
    sim.recompute_forces();
  }
  const auto exchange = parallel::world_size() > 1 ? split_whole_bed(sim, config.parallel) : nullptr;
  const double z0 = scenario::platen_z(platen);
  platen.velocity = config.load.platen_velocity_m_s;
  const auto write_trace = [&](std::uint64_t step) {
    if (!trace) return;
    const auto& loads = sim.wall_loads();
    *trace << fmt::format("{},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}\n", step, sim.time(), scenario::platen_z(platen),
                          z0 - scenario::platen_z(platen), loads[static_cast<std::size_t>(frame.platen)].normal / frame.area_m2,
                          loads[static_cast<std::size_t>(frame.bottom)].normal / frame.area_m2);
  };
  if (trace) *trace << "step,time_s,platen_z_m,travel_m,platen_stress_Pa,bottom_stress_Pa\n";
  write_trace(0);
  // The look-ahead (dem::Simulation::step) wherever the next step follows unread, as in a run,
  // and time blocks (--time-blocks) between the steps that are read.
  sim.settings().time_block_steps = bench_options.time_blocks;
  using StepEnd = dem::Simulation::StepEnd;
  const auto next_stop = [](std::uint64_t k, std::uint64_t end, std::uint64_t every) { return std::min(end, (k / every + 1) * every); };
  std::uint64_t k = 0;
  while (k < bench_options.warmup) {
    const std::uint64_t stop = trace ? next_stop(k, bench_options.warmup, bench_options.trace_every) : bench_options.warmup;
    sim.advance(stop - k, bench_options.steps > 0 || stop < bench_options.warmup ? StepEnd::next_drifted : StepEnd::settled);
    k = stop;
    if (trace && k % bench_options.trace_every == 0) write_trace(k);
  }
  const dem::PhaseTimes before = sim.phase_times();
  const std::uint64_t rebuilds_before = sim.rebuild_count();
  const std::uint64_t block_steps_before = sim.block_step_count(), blocks_before = sim.block_count();
  double output_s = 0;
  volatile double sink = 0;
  const double start = omp_get_wtime();
  const double cpu_start = process_cpu_s();
  for (std::uint64_t m = 0; m < bench_options.steps;) {
    std::uint64_t stop = next_stop(m, bench_options.steps, bench_options.sample_every);
    if (trace) stop = std::min(stop, m + (next_stop(k, UINT64_MAX, bench_options.trace_every) - k));
    const bool sample_after = stop % bench_options.sample_every == 0;
    sim.advance(stop - m, sample_after || stop == bench_options.steps ? StepEnd::settled : StepEnd::next_drifted);
    k += stop - m, m = stop;
    if (sample_after) {
      // The output phase of a run: one stress-strain row (Love-Weber stress, contact statistics).
      const double t0 = omp_get_wtime();
      const auto sample = analysis::sample_bed(sim, frame);
      sink = sink + sample.stress_Pa[2];
      output_s += omp_get_wtime() - t0;
    }
    if (trace && k % bench_options.trace_every == 0) write_trace(k);
  }
  RunResult r;
  r.threads = threads;
  r.ranks = parallel::world_size();
  r.timestep_s = sim.settings().timestep_s, r.skin_m = sim.settings().skin_m;
  r.timestep_description = setup.timestep_description;
  r.wall_s = exchange ? exchange->max(omp_get_wtime() - start) : omp_get_wtime() - start;  // the slowest rank's
  r.cpu_s = process_cpu_s() - cpu_start;
  const dem::PhaseTimes& after = sim.phase_times();
  r.neighbor_s = after.neighbor_s - before.neighbor_s;
  r.forces_s = after.forces_s - before.forces_s;
  r.integration_s = after.integration_s - before.integration_s;
  r.output_s = output_s;
  r.rebuilds = sim.rebuild_count() - rebuilds_before;
  r.block_steps = sim.block_step_count() - block_steps_before, r.blocks = sim.block_count() - blocks_before;
  r.particle_steps_per_s = static_cast<double>(bench_options.steps) * static_cast<double>(pebbles) / r.wall_s;
  r.pair_candidates = sim.pair_contacts().size();
  for (std::size_t c = 0; c < sim.pair_contacts().size(); ++c) r.touching_pairs += dem::pair_touching(sim.pair_contacts(), c);
  r.wall_candidates = sim.wall_contacts().size();
  r.platen_stress_Pa = sim.wall_loads()[static_cast<std::size_t>(frame.platen)].normal / frame.area_m2;
  r.engine_bytes = static_cast<double>(sim.memory_bytes());
  if (!exchange) {
    r.checksum = state_checksum(sim.particles());
    return r;
  }
  dem::SimulationState local;
  sim.save_state(local);
  r.checksum = state_checksum(parallel::gather_state(local).particles);  // on rank 0
  return r;
}

// run_once on `ranks` thread ranks; rank 0's result.
RunResult run_on_thread_ranks(const scenario::RunConfig& config, const dem::ParticleStore& packing, double platen_start_z,
                              int ranks) {
  RunResult result;
  parallel::run_as_thread_ranks(ranks, [&] {
    RunResult r = run_once(config, packing, platen_start_z, 1, nullptr);
    if (parallel::is_root_rank()) result = std::move(r);
    return 0;
  });
  return result;
}

// "2" for 2 OpenMP threads, "2 ranks" for 2 thread ranks of one thread each.
std::string row_label(const RunResult& r) { return r.ranks > 1 ? fmt::format("{} ranks", r.ranks) : std::to_string(r.threads); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int bench_command() {
  scenario::RunConfig config = bench_options.config_path.empty() ? scenario::RunConfig{} : io::read_config(bench_options.config_path);
  if (config.source.empty()) config.source = "defaults (bed A.1)";
  const auto thread_list = parse_int_list(bench_options.threads, "--threads");
  const auto rank_list = bench_options.ranks.empty() ? std::vector<int>{} : parse_int_list(bench_options.ranks, "--ranks");
  // The rows: thread counts, then thread-rank counts (ranks[t] > 1).
  std::vector<int> row_threads = thread_list, row_ranks(thread_list.size(), 1);
  for (int r : rank_list) row_threads.push_back(1), row_ranks.push_back(r);
  const auto tile = parse_int_list(bench_options.tile, "--tile");
  if (tile.size() != 2) throw InputError("--tile: expected NX,NY");
  if (bench_options.repeats < 1) throw InputError("--repeats: expected >= 1");
  if (bench_options.sample_every < 1 || bench_options.trace_every < 1) throw InputError("--sample-every/--trace-every: expected >= 1");

  const double rss_start = current_rss_bytes();
  const std::filesystem::path packing_file = bench_options.packing_path.empty() ? cached_packing(config)
                                                                          : std::filesystem::path(bench_options.packing_path);
  const StartState start_state = cached_preload(config, packing_file);
  // Every run gets the start state read and tiled afresh rather than a copy of a kept one, so that
  // the process's peak memory is one run's (what the engine needs), not a run's plus the bench's
  // kept copy of the bed (which added about 200 B a pebble to the peak with --repeats > 1).
  const scenario::RunConfig untiled_config = config;
  const auto make_start = [&] {
    return tile_packing(load_packing(start_state.csv, untiled_config), tile[0], tile[1], untiled_config.bed.half_width_x_m,
                        untiled_config.bed.half_width_y_m);
  };
  dem::ParticleStore packing = make_start();
  config.bed.half_width_x_m *= tile[0];
  config.bed.half_width_y_m *= tile[1];
  config.bed.n_pebbles = packing.size();
  const double n = static_cast<double>(packing.size());
  const double rss_loaded = current_rss_bytes();

  std::cout << fmt::format("pebbledem bench: {} pebbles ({} x {} tiles of {}), box {:.4g} x {:.4g} mm, {} steps after {} warm-up, "
                           "{} repeats, platen {:.4g} mm/s, a stress row every {} steps, time blocks: {}\n",
                           packing.size(), tile[0], tile[1], start_state.csv.string(), 2e3 * config.bed.half_width_x_m,
                           2e3 * config.bed.half_width_y_m, bench_options.steps, bench_options.warmup, bench_options.repeats,
                           config.load.platen_velocity_m_s * 1e3, bench_options.sample_every,
                           bench_options.time_blocks == 0 ? std::string("auto") : std::to_string(bench_options.time_blocks));

  std::ofstream trace_stream;
  if (!bench_options.trace_path.empty()) {
    trace_stream.open(bench_options.trace_path);
    if (!trace_stream) throw InputError("cannot write " + bench_options.trace_path);
  }
  // Interleave thread counts across repeats so that a change of machine load hits all of them.
  std::vector<std::vector<RunResult>> results(row_threads.size());
  for (int rep = 0; rep < bench_options.repeats; ++rep)
    for (std::size_t t = 0; t < row_threads.size(); ++t) {
      std::ofstream* trace = rep == 0 && t == 0 && trace_stream.is_open() ? &trace_stream : nullptr;
      const bool first = rep == 0 && t == 0;
      results[t].push_back(row_ranks[t] > 1 ? run_on_thread_ranks(config, make_start(), start_state.platen_z_m, row_ranks[t])
                                            : run_once(config, first ? std::move(packing) : make_start(), start_state.platen_z_m,
                                                       row_threads[t], trace));
      const auto& r = results[t].back();
      if (!bench_options.quiet)
        std::cerr << fmt::format("bench: repeat {} {}: {:.3f} s, {:.4g} M particle-steps/s\n", rep + 1, row_label(r), r.wall_s,
                                 r.particle_steps_per_s / 1e6);
    }
  const double rss_peak = peak_rss_bytes();
  const double timestep = results[0][0].timestep_s, skin = results[0][0].skin_m;
  std::cout << results[0][0].timestep_description << "\n";

  nlohmann::json j;
  j["pebbles"] = static_cast<std::size_t>(n);
  j["tile"] = tile;
  j["packing"] = packing_file.string();
  j["start_state"] = start_state.csv.string();
  j["preload_Pa"] = bench_options.preload_Pa;
  j["platen_start_z_m"] = start_state.platen_z_m;
  // What an equivalent deck for another code needs (bench/vs_liggghts.sh).
  j["half_width_x_m"] = config.bed.half_width_x_m;
  j["half_width_y_m"] = config.bed.half_width_y_m;
  j["periodic_x"] = config.bed.periodic_x;
  j["skin_m"] = skin;
  j["gravity_m_s2"] = config.time.gravity_m_s2;
  j["friction"] = config.contact.friction;
  j["wall_friction"] = config.contact.wall_friction;
  j["restitution"] = config.contact.restitution;
  j["limit_force"] = config.contact.limit_force;
  j["rolling_friction"] = config.contact.rolling_friction;
  j["wall_E_Pa"] = config.walls.E_Pa;
  j["wall_poisson_ratio"] = config.walls.poisson_ratio;
  j["steps"] = bench_options.steps;
  j["warmup"] = bench_options.warmup;
  j["time_block_steps"] = bench_options.time_blocks;
  j["repeats"] = bench_options.repeats;
  j["timestep_s"] = timestep;
  j["platen_velocity_m_s"] = config.load.platen_velocity_m_s;
  j["peak_rss_bytes"] = rss_peak;
  j["rss_before_packing_bytes"] = rss_start;
  j["rss_after_packing_bytes"] = rss_loaded;
  j["peak_rss_bytes_per_pebble"] = rss_peak / n;
  j["peak_rss_above_start_bytes_per_pebble"] = (rss_peak - rss_start) / n;

  std::cout << fmt::format("{:>7} {:>12} {:>10} {:>12} {:>12} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>18}\n", "threads",
                           "Mpst/s med", "min-max", "ns/pst/core", "Mpst/CPU-s", "neigh%", "forces%", "integr%", "output%",
                           "other%", "rebuilds", "checksum");
  bool deterministic = true;
  double base_rate = 0;
  for (std::size_t t = 0; t < row_threads.size(); ++t) {
    const auto& rs = results[t];
    std::vector<double> rate, wall, nb, fo, in, ou, cpu_rate;
    for (const auto& r : rs) {
      rate.push_back(r.particle_steps_per_s), wall.push_back(r.wall_s);
      cpu_rate.push_back(static_cast<double>(bench_options.steps) * n / r.cpu_s);
      nb.push_back(r.neighbor_s / r.wall_s), fo.push_back(r.forces_s / r.wall_s);
      in.push_back(r.integration_s / r.wall_s), ou.push_back(r.output_s / r.wall_s);
      if (r.checksum != results[0][0].checksum) deterministic = false;
    }
    const double med = median(rate);
    if (t == 0) base_rate = med;
    const double share_n = median(nb), share_f = median(fo), share_i = median(in), share_o = median(ou);
    const double other = 1.0 - share_n - share_f - share_i - share_o;
    std::cout << fmt::format("{:>7} {:>12.4g} {:>4.3g}-{:<5.3g} {:>12.4g} {:>12.4g} {:>8.1f} {:>8.1f} {:>8.1f} {:>8.1f} {:>8.1f} {:>8} "
                             "{:>18x}\n",
                             row_label(rs[0]), med / 1e6, *std::min_element(rate.begin(), rate.end()) / 1e6,
                             *std::max_element(rate.begin(), rate.end()) / 1e6, 1e9 * row_threads[t] * row_ranks[t] / med,
                             median(cpu_rate) / 1e6,
                             100 * share_n,
                             100 * share_f, 100 * share_i, 100 * share_o, 100 * other, rs[0].rebuilds, rs[0].checksum);
    nlohmann::json e;
    e["threads"] = row_threads[t];
    e["ranks"] = row_ranks[t];
    e["particle_steps_per_s_median"] = med;
    e["particle_steps_per_s"] = rate;
    e["wall_s"] = wall;
    e["particle_steps_per_cpu_s_median"] = median(cpu_rate);
    e["speedup_vs_first"] = med / base_rate;
    e["share_neighbor"] = share_n, e["share_forces"] = share_f, e["share_integration"] = share_i, e["share_output"] = share_o;
    e["rebuilds"] = rs[0].rebuilds;
    e["checksum"] = fmt::format("{:016x}", rs[0].checksum);
    e["platen_stress_Pa"] = rs[0].platen_stress_Pa;
    j["runs"].push_back(e);
  }
  const RunResult& any = results[0][0];
  j["pair_candidates"] = any.pair_candidates;
  j["touching_pairs"] = any.touching_pairs;
  j["wall_candidates"] = any.wall_candidates;
  j["engine_bytes_per_pebble"] = any.engine_bytes / n;
  j["timed_steps_in_time_blocks"] = any.block_steps;
  j["time_blocks"] = any.blocks;
  j["bitwise_identical_across_threads"] = deterministic;
  for (std::size_t t = 1; t < row_threads.size(); ++t)
    std::cout << fmt::format("speed-up {} vs {}: {:.3f}\n", row_label(results[t][0]), row_label(results[0][0]),
                             j["runs"][t]["particle_steps_per_s_median"].get<double>() / base_rate);
  std::cout << fmt::format("contacts at the end: {} pair candidates ({:.2f} per pebble), {} touching ({:.2f} per pebble), {} wall "
                           "candidates; platen stress {:.4g} kPa\n",
                           any.pair_candidates, static_cast<double>(any.pair_candidates) / n, any.touching_pairs, static_cast<double>(any.touching_pairs) / n,
                           any.wall_candidates, any.platen_stress_Pa / 1e3);
  if (bench_options.time_blocks != 1)
    std::cout << fmt::format("time blocks: {} of the {} timed steps in {} blocks (first run)\n", any.block_steps, bench_options.steps,
                             any.blocks);
  std::cout << fmt::format("memory: peak RSS {:.1f} MB = {:.0f} B/pebble ({:.0f} B/pebble above the {:.1f} MB at start); "
                           "engine arrays {:.0f} B/pebble\n",
                           rss_peak / 1e6, rss_peak / n, (rss_peak - rss_start) / n, rss_start / 1e6, any.engine_bytes / n);
  std::cout << "final state bitwise identical for every thread count" << (rank_list.empty() ? "" : ", rank count") << " and repeat: "
            << (deterministic ? "yes" : "NO") << "\n";
  if (!bench_options.json_path.empty()) io::write_file_atomically(bench_options.json_path, j.dump(2) + "\n");
  return deterministic ? 0 : 5;
}

const CommandRegistration bench_registration{
    {"bench", 90,
     [](CLI::App& command) -> std::function<int()> {
       command.add_option("config", bench_options.config_path, "Run configuration (TOML); default: the paper's bed A.1")
           ->check(CLI::ExistingFile);
       command.add_option("--packing", bench_options.packing_path, "Packing CSV to start from (default: the cached packing of the config)")
           ->check(CLI::ExistingFile);
       command.add_option("--cache", bench_options.cache_dir, "Folder that keeps packings between runs")->capture_default_str();
       command.add_option("--steps", bench_options.steps, "Timed compression steps per run")->capture_default_str();
       command.add_option("--warmup", bench_options.warmup, "Untimed steps before them")->capture_default_str();
       command.add_option("--repeats", bench_options.repeats, "Runs per thread count (the median is reported)")->capture_default_str();
       command.add_option("--threads", bench_options.threads, "Comma-separated thread counts")->capture_default_str();
       command.add_option("--ranks", bench_options.ranks,
                          "Also comma-separated thread-rank counts (the bed split as `run --ranks N` splits it, one thread a rank)");
       command.add_option("--tile", bench_options.tile, "Repeat the packing NX,NY times in x and y (scaling)")->capture_default_str();
       command.add_option("--preload-Pa", bench_options.preload_Pa,
                          "Start from the bed compressed to this platen stress (cached; 0: the settled packing)")
           ->capture_default_str();
       command.add_option("--preload-hold", bench_options.preload_hold_s, "Hold at the preload stress [s] before saving")
           ->capture_default_str();
       command.add_option("--time-blocks", bench_options.time_blocks,
                          "Steps per time block: 0 auto (16 from 40,000 pebbles, as a run), 1 none; 1 thread only "
                          "(docs/performance.md)")
           ->capture_default_str();
       command.add_option("--sample-every", bench_options.sample_every, "Steps between stress rows (the output phase)")->capture_default_str();
       command.add_option("--trace", bench_options.trace_path, "CSV of platen travel and stress (first run)");
       command.add_option("--trace-every", bench_options.trace_every, "Steps between trace rows")->capture_default_str();
       command.add_option("--json", bench_options.json_path, "Write the results as JSON");
       command.add_flag("--quiet,-q", bench_options.quiet, "No progress on stderr");
       return bench_command;
     },
     "Benchmark the engine on the paper's bed: particle-steps/s, phase shares, memory, 1 vs 2 threads (or thread ranks)"}};
}  // namespace

}  // namespace pebbledem::cli
