// `[mpirun -np N] pebbledem scale [CONFIG] --packing FILE --platen-z Z`: the MPI scale-out
// benchmark (docs/scaling.md, docs/performance-mpi.md). A packed bed (e.g. the cached
// 3 MPa state of `pebbledem bench`), optionally tiled NX x NY times in x and y (the paper's bed
// widened), is compressed by the platen for a fixed number of steps on however many ranks mpirun
// started. Prints particle-steps per second (median of the repeats, the slowest rank's wall time),
// and per rank the split of a step into compute, halo exchange and reductions, the halo's size and
// bytes per step, and peak memory per pebble: the inputs of the cost model in docs/scaling.md.
#include <omp.h>

#include <algorithm>
#include <iostream>
#include <limits>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/command_registry.h"
#include "cli/parallel_run.h"
#include "cli/run_support.h"
#include "common/error.h"
#include "io/atomic_file.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "parallel/communicator.h"
#include "parallel/halo_exchange.h"
#include "parallel/mpi_session.h"
#include "parallel/state_transfer.h"
#include "scenario/bed_geometry.h"
#include "scenario/compression.h"

namespace pebbledem::cli {
namespace {

struct ScaleOptions {
  std::string config_path;
  std::string packing_path;
  std::string json_path;
  std::string tile = "1,1";
  std::string grid;  // "X,Y,Z" sub-domains per axis (0 = chosen); empty: the config's [parallel]
  std::string write_packing;  // write the (tiled) bed as a packing file and stop
  double platen_z_m = 0;
  std::uint64_t steps = 500;
  std::uint64_t warmup = 50;
  int repeats = 3;
  int threads = 0;
  int ranks = 0;  // > 1: thread ranks (parallel/communicator.h) instead of mpirun's
  bool work_cpu = false;  // the ranks' CPU time outside their messages (HaloExchange::account_cpu)
};
ScaleOptions scale_options;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

int scale_command() {
  if (scale_options.ranks > 1 && !parallel::in_thread_ranks()) return run_on_ranks(scale_options.ranks, scale_command);
  if (scale_options.packing_path.empty()) throw InputError("scale: give --packing FILE (a packed bed, e.g. pebbledem bench's cache)");
  auto config = scale_options.config_path.empty() ? io::parse_config("", "defaults") : io::read_config(scale_options.config_path);
  CommonRunOptions run_options;
  run_options.threads = scale_options.threads;
  const int threads = apply_threads(run_options);
  int nx = 1, ny = 1;
  if (std::sscanf(scale_options.tile.c_str(), "%d,%d", &nx, &ny) != 2 || nx < 1 || ny < 1) throw InputError("--tile: expected NX,NY");
  const int ranks = parallel::world_size(), rank = parallel::world_rank();
  const bool root = rank == 0;
  const double rss_start = peak_rss_bytes();

  dem::ParticleStore packing = tile_packing(load_packing(scale_options.packing_path, config), nx, ny, config.bed.half_width_x_m, config.bed.half_width_y_m);
  config.bed.half_width_x_m *= nx;
  config.bed.half_width_y_m *= ny;
  const std::size_t pebbles = packing.size();
  if (!scale_options.write_packing.empty()) {  // the widened bed as a file (a `run --packing` of it)
    if (root) {
      io::write_packing_csv(scale_options.write_packing, packing);
      std::cerr << fmt::format("scale: wrote {} pebbles ({} x {} tiles) to {}\n", pebbles, nx, ny, scale_options.write_packing);
    }
    return 0;
  }
  auto setup = scenario::make_compression(config, std::move(packing));
  dem::Simulation& sim = setup.simulation;
  dem::PlaneWall& platen = sim.walls()[static_cast<std::size_t>(setup.frame.platen)];
  if (scale_options.platen_z_m > 0) {
    scenario::set_platen_z(platen, scale_options.platen_z_m);  // the bed under load, where the preload left it
    sim.invalidate_neighbors();
    sim.recompute_forces();
  }
  platen.velocity = config.load.platen_velocity_m_s;
  std::unique_ptr<parallel::HaloExchange> exchange;
  if (ranks > 1) {
    if (!scale_options.grid.empty() && std::sscanf(scale_options.grid.c_str(), "%d,%d,%d", &config.parallel.grid_x, &config.parallel.grid_y,
                                             &config.parallel.grid_z) != 3)
      throw InputError("--grid: expected X,Y,Z sub-domains per axis (0 = chosen), e.g. 1,2,1");
    exchange = split_whole_bed(sim, config.parallel);
    exchange->account_cpu(scale_options.work_cpu);
  }
  if (root)
    std::cerr << fmt::format("scale: {} pebbles ({} x {} tiles), {} ranks x {} threads{}{}, {} steps x {} after {} warm-up\n", pebbles,
                             nx, ny, ranks, threads, exchange ? ": " : "", exchange ? exchange->decomposition().describe() : "",
                             scale_options.steps, scale_options.repeats, scale_options.warmup);
  // The look-ahead (dem::Simulation::step) wherever the next step follows unread, as in a run.
  using StepEnd = dem::Simulation::StepEnd;
  for (std::uint64_t k = 0; k < scale_options.warmup; ++k)
    sim.step(k + 1 < scale_options.warmup ? StepEnd::next_drifted : StepEnd::settled);

  std::vector<double> wall, rates, halo, reduce, cpu, compute, mpi_cpu;
  for (int r = 0; r < scale_options.repeats; ++r) {
    parallel::barrier();
    const double halo0 = exchange ? exchange->statistics().halo_seconds : 0.0;
    const double mpi_cpu0 = exchange ? exchange->statistics().mpi_cpu_seconds : 0.0;
    const auto& t = sim.phase_times();
    const double phases0 = t.forces_s + t.integration_s;
    const double reduce0 = exchange ? exchange->statistics().reduction_seconds : 0.0;
    const double start = omp_get_wtime(), cpu_start = rank_cpu_s();
    for (std::uint64_t k = 0; k < scale_options.steps; ++k)
      sim.step(k + 1 < scale_options.steps ? StepEnd::next_drifted : StepEnd::settled);
    const double mine = omp_get_wtime() - start;
    cpu.push_back(rank_cpu_s() - cpu_start);
    mpi_cpu.push_back(exchange ? exchange->statistics().mpi_cpu_seconds - mpi_cpu0 : 0.0);
    parallel::barrier();
    const double slowest = exchange ? exchange->max(mine) : mine;
    wall.push_back(slowest);
    rates.push_back(static_cast<double>(pebbles) * static_cast<double>(scale_options.steps) / slowest);
    halo.push_back(exchange ? exchange->statistics().halo_seconds - halo0 : 0.0);
    reduce.push_back(exchange ? exchange->statistics().reduction_seconds - reduce0 : 0.0);
    // Forces and integration: this rank's arithmetic between the messages (list rebuilds aside).
    compute.push_back(t.forces_s + t.integration_s - phases0);
  }
  const auto per_rank = [](double v) { return parallel::all_gather(v); };
  const double step_s = median(wall) / static_cast<double>(scale_options.steps);
  const double halo_step = median(halo) / static_cast<double>(scale_options.steps);
  const double reduce_step = median(reduce) / static_cast<double>(scale_options.steps);
  const auto owned = per_rank(static_cast<double>(sim.particles().size()));
  const auto halo_copies = per_rank(exchange ? static_cast<double>(exchange->statistics().halo_copies) : 0.0);
  const auto refresh_bytes = per_rank(exchange ? exchange->statistics().refresh_bytes : 0.0);
  const auto halo_s = per_rank(halo_step), reduce_s = per_rank(reduce_step);
  const auto compute_s = per_rank(median(compute) / static_cast<double>(scale_options.steps));
  const auto rss = per_rank(peak_rss_bytes());
  // The quickest of each kind of meeting, null for a kind the run never held (the steps that
  // drift ahead end in one meeting, HaloExchange::sum_max_and_refresh, and refresh nothing apart).
  const auto fastest = [&](double parallel::ExchangeStatistics::*seconds) {
    const double v = exchange ? exchange->statistics().*seconds : 0.0;
    return per_rank(v < 1e299 ? v : std::numeric_limits<double>::quiet_NaN());
  };
  const auto fastest_refresh = fastest(&parallel::ExchangeStatistics::fastest_refresh_seconds);
  const auto fastest_sum = fastest(&parallel::ExchangeStatistics::fastest_sum_seconds);
  const auto fastest_step_end = fastest(&parallel::ExchangeStatistics::fastest_step_end_seconds);
  // CPU time of every rank (all its threads) per step: what the split costs in work, whatever
  // share of the cores a loaded machine leaves each rank.
  const auto cpu_step = per_rank(median(cpu) / static_cast<double>(scale_options.steps));
  double cpu_total = 0;
  for (double v : cpu_step) cpu_total += v;
  // CPU time outside MPI calls: the ranks' own work, waiting excluded (one thread per rank).
  const auto work_step = per_rank((median(cpu) - median(mpi_cpu)) / static_cast<double>(scale_options.steps));
  double work_total = 0;
  for (double v : work_step) work_total += v;
  // The final state, gathered on rank 0 (the same bits as a serial run's: `checksum`).
  dem::SimulationState local;
  sim.save_state(local);
  const std::uint64_t checksum = state_checksum(parallel::gather_state(local).particles);  // on rank 0
  // Thread ranks share one process: its peak once, not once a rank.
  double rss_total = 0;
  for (double v : rss) rss_total += v;
  if (parallel::in_thread_ranks()) rss_total = rss[0];
  if (!root) return 0;

  nlohmann::json j;
  j["pebbles"] = pebbles;
  j["tile"] = {nx, ny};
  j["ranks"] = ranks;
  j["ranks_are"] = parallel::in_thread_ranks() ? "threads" : "MPI processes";
  j["threads_per_rank"] = threads;
  j["decomposition"] = exchange ? exchange->decomposition().describe() : "serial";
  j["steps"] = scale_options.steps;
  j["repeats"] = scale_options.repeats;
  j["particle_steps_per_s"] = rates;
  j["particle_steps_per_s_median"] = median(rates);
  j["seconds_per_step_median"] = step_s;
  j["ns_per_particle_step_per_rank"] = 1e9 * step_s * ranks / static_cast<double>(pebbles);
  j["rank_pebbles"] = owned;
  j["rank_halo_copies"] = halo_copies;
  j["rank_halo_bytes_sent_per_step"] = refresh_bytes;
  j["rank_halo_seconds_per_step"] = halo_s;
  j["rank_fastest_refresh_seconds"] = fastest_refresh;
  j["rank_fastest_sum_seconds"] = fastest_sum;
  j["rank_fastest_step_end_seconds"] = fastest_step_end;
  j["rank_compute_seconds_per_step"] = compute_s;
  // Arithmetic per particle-step of each rank (its own pebbles): the extra work of the split
  // (pairs across a face computed on both sides, halo copies binned) against one rank's.
  std::vector<double> compute_ns;
  for (std::size_t r = 0; r < compute_s.size(); ++r) compute_ns.push_back(owned[r] > 0 ? 1e9 * compute_s[r] / owned[r] : 0.0);
  j["rank_compute_ns_per_particle_step"] = compute_ns;
  j["rank_reduction_seconds_per_step"] = reduce_s;
  j["rank_peak_rss_bytes"] = rss;
  j["rank_cpu_seconds_per_step"] = cpu_step;
  j["particle_steps_per_cpu_s"] = static_cast<double>(pebbles) / cpu_total;
  // Without --work-cpu (or serially) the messages' CPU time is not taken: the work is all the CPU time.
  j["work_cpu_measured"] = scale_options.work_cpu || !exchange;
  j["rank_work_cpu_seconds_per_step"] = work_step;
  j["ns_work_cpu_per_particle_step"] = 1e9 * work_total / static_cast<double>(pebbles);
  j["ns_cpu_per_particle_step"] = 1e9 * cpu_total / static_cast<double>(pebbles);
  j["peak_rss_bytes_per_pebble"] = rss_total / static_cast<double>(pebbles);
  j["rss_at_start_bytes_rank0"] = rss_start;
  j["rebuilds"] = sim.rebuild_count();
  j["timestep_s"] = sim.settings().timestep_s;
  j["checksum"] = fmt::format("{:016x}", checksum);
  j["platen_stress_Pa"] = sim.wall_loads()[static_cast<std::size_t>(setup.frame.platen)].normal / setup.frame.area_m2;
  const std::string text = j.dump(2) + "\n";
  if (!scale_options.json_path.empty()) io::write_file_atomically(scale_options.json_path, text);
  std::cout << fmt::format("{} pebbles on {} ranks x {} threads: {:.3g} particle-steps/s (median of {}; {:.3g} s per step), "
                           "{:.3g} particle-steps per CPU-second; halo {:.3g} s, reductions {:.3g} s per step on rank 0; "
                           "peak RSS {:.0f} B per pebble; checksum {:016x}\n",
                           pebbles, ranks, threads, median(rates), scale_options.repeats, step_s, static_cast<double>(pebbles) / cpu_total,
                           halo_step, reduce_step, rss_total / static_cast<double>(pebbles), checksum);
  return 0;
}

const CommandRegistration scale_registration{
    {"scale", 90,
     [](CLI::App& command) -> std::function<int()> {
       command.add_option("config", scale_options.config_path, "Run configuration (TOML) of the bed in the packing; default: bed A.1")
           ->check(CLI::ExistingFile);
       command.add_option("--packing", scale_options.packing_path, "Packed bed (packing CSV), e.g. pebbledem bench's cached preload state")
           ->required()
           ->check(CLI::ExistingFile);
       command.add_option("--platen-z-m", scale_options.platen_z_m, "Start the platen here [m] (the preload's; 0: on the bed)");
       command.add_option("--tile", scale_options.tile, "Repeat the packing NX,NY times in x and y (the bed widened)")->capture_default_str();
       command.add_option("--grid", scale_options.grid, "Sub-domains per axis X,Y,Z (0 = chosen; default: the config's [parallel])");
       command.add_option("--steps", scale_options.steps, "Timed steps per repeat")->capture_default_str();
       command.add_option("--warmup", scale_options.warmup, "Steps before timing")->capture_default_str();
       command.add_option("--repeats", scale_options.repeats, "Timed repeats (the median is reported)")->capture_default_str()->check(CLI::Range(1, 100));
       command.add_option("--threads", scale_options.threads, "OpenMP threads per rank (default: OMP_NUM_THREADS; 1 with --ranks)")
           ->check(CLI::Range(1, 1024));
       command.add_option("--ranks", scale_options.ranks, "Split the bed between N thread ranks of this process instead of mpirun's ranks")
           ->check(CLI::Range(1, 1024));
       command.add_option("--json", scale_options.json_path, "Also write the figures as JSON");
       command.add_flag("--work-cpu", scale_options.work_cpu,
                        "Also take each rank's CPU time inside its messages and reductions, for the JSON's work CPU figures (two "
                        "system calls a message: a few percent of a step)");
       command.add_option("--write-packing", scale_options.write_packing,
                          "Write the (tiled) bed as a packing CSV and stop (a bed for `run --packing`)");
       return scale_command;
     },
     "Scale-out benchmark: a packed (optionally tiled) bed compressed for N steps on the ranks mpirun started (or --ranks N threads)"}};

}  // namespace
}  // namespace pebbledem::cli
