#include "cli/parallel_run.h"
#include "cli/run_support.h"

#include <omp.h>

#include <csignal>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "common/error.h"
#include "io/atomic_file.h"
#include "io/checkpoint.h"
#include "io/compression_outputs.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "parallel/communicator.h"
#include "parallel/halo_exchange.h"
#include "parallel/mpi_session.h"
#include "parallel/parallel_outputs.h"
#include "parallel/state_transfer.h"
#include "scenario/compression.h"
#include "scenario/packing.h"

namespace pebbledem::cli {

std::string describe_packing(const scenario::PackResult& p);
void write_packing_outputs(const std::filesystem::path& dir, const scenario::PackResult& p, nlohmann::json summary);

namespace {

// Everything a decomposed run needs besides the programme, on every rank; `files` on rank 0 only.
struct ParallelRun {
  std::filesystem::path dir;
  const scenario::RunConfig* config = nullptr;
  scenario::CompressionSetup* setup = nullptr;
  std::unique_ptr<io::CompressionFiles> files;
  std::unique_ptr<parallel::ParallelCompressionFiles> observer;
  std::unique_ptr<parallel::HaloExchange> exchange;
  nlohmann::json summary;
  std::uint64_t packing_hash = 0;
  std::uint64_t checkpoint_every_steps = 0;
  int threads = 1;
  bool quiet = false;
};

// Splits the bed and records how: every rank holds all of it (`replicated`: a gathered
// checkpoint) or its part of it (a distributed start).
void split(ParallelRun& r, bool replicated) {
  auto& sim = r.setup->simulation;
  r.exchange = std::make_unique<parallel::HaloExchange>(sim.particles(), sim.domain(), parallel::halo_width(sim, !replicated),
                                                        load_balance(r.config->parallel), grid_request(r.config->parallel),
                                                        replicated);
  sim.redistribute(r.exchange.get(), replicated);
  r.summary[ranks_summary_key()] = parallel::world_size();
  r.summary["decomposition"] = r.exchange->decomposition().describe();
  if (parallel::is_root_rank()) std::cout << fmt::format("split between {} {}: {}\n", parallel::world_size(), rank_kind(), r.exchange->decomposition().describe());
}

void fill_checkpoint(io::Checkpoint& c, const ParallelRun& r, dem::SimulationState whole, const scenario::CompressionState& programme) {
  c.config_hash = io::config_hash(*r.config);
  c.packing_hash = r.packing_hash;
  c.config_text = io::describe_config(*r.config);
  c.summary_json = r.summary.dump();
  c.simulation = std::move(whole);
  c.frame = r.setup->frame;
  c.timestep_description = r.setup->timestep_description;
  c.compression = programme;
}

// The loop of cli/checkpointed_run.cpp with every decision agreed between ranks and checkpoints
// gathered on rank 0, which hands them to its output thread (io/compression_outputs.h).
int drive(scenario::CompressionRun& run, ParallelRun& r) {
  const std::filesystem::path path = r.dir / io::kCheckpointName;
  const double session_start = omp_get_wtime();
  // Rank 0's last checkpoint: a fresh one for each save, freed once the writer has it on disk
  // (the gathered state is fresh anyway; kept, it would hold a whole bed's state between saves).
  std::shared_ptr<io::Checkpoint> checkpoint;
  const auto save = [&](const dem::SimulationState* good, scenario::CompressionState programme, bool wait) {
    programme.wall_time_s += omp_get_wtime() - session_start;
    r.observer->commit_snapshot();  // the checkpoint counts the last snapshot: its .pvtu goes first
    dem::SimulationState local;
    if (good) local = *good;
    else run.simulation().save_list_free_state(local);  // all that gather_state reads
    dem::SimulationState whole = parallel::gather_state(local);
    if (!r.files) return;  // not rank 0
    checkpoint = std::make_shared<io::Checkpoint>();
    fill_checkpoint(*checkpoint, r, std::move(whole), programme);
    // After the rows it counts reach the disk (CompressionFiles::write_after_rows).
    r.files->write_after_rows([path, c = std::shared_ptr<const io::Checkpoint>(checkpoint)] { io::write_checkpoint(path, *c); });
    if (!wait) checkpoint.reset();  // the job's reference is the last
    if (wait) r.files->writer().drain();
  };
  run.on_guard_failure = [&](const dem::SimulationState& good, const scenario::CompressionState& programme) {
    save(&good, programme, true);
    if (parallel::is_root_rank()) {
      io::write_packing_csv(r.dir / "state_before_failure.csv", checkpoint->simulation.particles);
      std::cerr << fmt::format("the last state that passed the guards (step {}) is in {} and state_before_failure.csv\n",
                               good.steps, path.string());
    }
    // Every rank throws next. The first thread rank to throw aborts the team, and a rank still in
    // a collective then stops there: rank 0, gathering the state, wrote no checkpoint at all
    // (NumericalGuards.SplitRunLeavesTheWholeLastGoodState, now and then under load). So none
    // goes on before rank 0 has written both files.
    parallel::barrier();
  };
  run.keep_good_states();

  const double interval = r.config->output.checkpoint_interval_s;
  double next_checkpoint = omp_get_wtime() + interval;
  {  // SIGINT and SIGTERM checkpoint and stop the run while it steps
    const StopSignalScope signals;
    // After step k: a checkpoint by the step count; the ranks agree on the signals and the clock
    // every kAgreeEvery steps. The look-ahead (dem::Simulation::step) but before the steps either
    // may follow.
    const auto due_by_steps = [&](std::uint64_t k) { return r.checkpoint_every_steps > 0 && k % r.checkpoint_every_steps == 0; };
    const auto agreeing = [](std::uint64_t k) { return k % kAgreeEvery == 0; };
    const auto may_save_after = [&](std::uint64_t k) { return due_by_steps(k) || agreeing(k); };
    while (!run.finished()) {
      const std::uint64_t next = run.state().iteration + 1;
      run.step(may_save_after(next) ? dem::Simulation::StepEnd::settled : dem::Simulation::StepEnd::next_drifted);
      const std::uint64_t k = run.state().iteration;
      bool by_clock = false;
      if (agreeing(k)) {
        const int sig = static_cast<int>(r.exchange->max(static_cast<double>(signals.received())));
        if (sig) {
          save(nullptr, run.state(), true);
          if (parallel::is_root_rank())
            std::cerr << fmt::format("\ninterrupted by {} at step {}: checkpoint written to {}; resume with: {}pebbledem run "
                                     "--resume {}{}\n",
                                     sig == SIGINT ? "SIGINT" : "SIGTERM", run.simulation().step_count(), path.string(),
                                     parallel::in_thread_ranks() ? "" : "mpirun -np N ", r.dir.string(),
                                     parallel::in_thread_ranks() ? " --ranks N" : "");
          return 128 + sig;
        }
        by_clock = interval > 0 && r.exchange->max(parallel::is_root_rank() && omp_get_wtime() >= next_checkpoint ? 1.0 : 0.0) > 0;
      }
      if ((due_by_steps(k) || by_clock) && !run.finished()) {
        save(nullptr, run.state(), false);
        next_checkpoint = omp_get_wtime() + interval;
      }
    }
  }

  const auto result = run.finish();
  r.observer->commit_snapshot();
  const auto& stats = r.exchange->statistics();
  const std::uint64_t migrated = r.exchange->sum(stats.migrated_pebbles);
  const std::uint64_t halo = r.exchange->sum(stats.halo_copies);
  dem::SimulationState local;
  run.simulation().save_state(local);
  const auto peak_rss = parallel::all_gather(peak_rss_bytes());  // before the gather adds the whole bed on rank 0
  // Each rank's force and integration seconds, waiting excluded: what the time balance evens out.
  const auto& times = run.simulation().phase_times();
  const auto work_s = parallel::all_gather(times.forces_s + times.integration_s);
  const auto pebbles = parallel::all_gather(static_cast<double>(run.simulation().particles().size()));
  dem::SimulationState whole = parallel::gather_state(local);
  if (!parallel::is_root_rank()) return 0;
  r.summary["rank_peak_rss_bytes"] = peak_rss;
  r.summary["rank_work_seconds"] = work_s;
  r.summary["rank_pebbles_at_end"] = pebbles;
  const dem::Simulation gathered(std::move(whole));
  double height = 0, total = 0, bulk = 0;
  scenario::measure_packing(gathered.particles(), r.setup->frame.area_m2, height, total, bulk);
  r.summary["final_packing_fraction_bulk"] = bulk;
  r.summary["rebalances"] = stats.rebalances;
  r.summary["migrated_pebbles"] = migrated;
  r.summary["halo_copies_at_last_rebuild"] = halo;
  r.summary["rank0_halo_seconds"] = stats.halo_seconds;
  r.summary["rank0_reduction_seconds"] = stats.reduction_seconds;
  // The process's peak so far: every thread rank's, or rank 0's alone under MPI.
  r.summary["peak_rss_bytes"] = peak_rss_bytes();
  r.files->finish(gathered, result, r.summary);
  std::error_code ec;
  std::filesystem::remove(path, ec);  // the outputs are complete: nothing left to resume

  std::cout << fmt::format("bed height at seating {:.4g} mm (first contact {:.4g} mm)\n", result.bed_height_at_seating_m * 1e3,
                           result.bed_height_at_contact_m * 1e3);
  const auto& config = *r.config;
  if (config.load.mode == scenario::LoadMode::cycle) {
    std::cout << fmt::format("strain at {:.3g} MPa: {:.3f} % (from first contact {:.3f} %), residual strain {:.3f} %\n",
                             result.peak_stress_Pa / 1e6, 100 * result.strain_at_peak, 100 * result.strain_at_peak_from_contact,
                             100 * result.residual_strain);
    std::cout << fmt::format("max contact force at peak {:.3g} N\n", result.max_contact_force_N);
  }
  std::cout << fmt::format("inertial number (max on loading above seating) {:.2e}: {}\n", result.max_inertial_number,
                           result.max_inertial_number < 1e-3 ? "quasi-static" : "NOT quasi-static (I >= 1e-3): lower the platen speed");
  std::cout << fmt::format("{} steps in {:.1f} s: {:.3g} particle-steps/s on {} {} x {} threads ({} rebalances, {} "
                           "pebbles migrated)\n",
                           result.steps, result.wall_time_s, result.particle_steps_per_s, parallel::world_size(), rank_kind(), r.threads,
                           stats.rebalances, migrated);
  std::cout << "wrote " << r.dir.string() << "/{stress_strain.csv,contacts_at_peak.csv,summary.json,particles.csv,...}\n";
  return config.load.mode == scenario::LoadMode::cycle && !(result.reached_peak && result.unloaded) ? 4 : 0;
}

}  // namespace

int parallel_fresh_run(const CommonRunOptions& options, const std::string& packing_path, std::uint64_t checkpoint_every_steps) {
  if (options.config_path.empty() || options.out_dir.empty())
    throw InputError("run: give a CONFIG and --out DIR (or --resume DIR to continue a run)");
  const auto config = io::read_config(options.config_path);
  parallel::on_root_then_share([&] { io::prepare_output_dir(options.out_dir, options.force); });
  ParallelRun r;
  r.dir = options.out_dir;
  r.config = &config;
  r.threads = apply_threads(options);
  r.checkpoint_every_steps = checkpoint_every_steps;
  r.summary = provenance(config, r.threads);
  // A distributed start: each rank holds only its part of the bed from the outset. From a packing
  // file every rank reads the rows (about 120 B a pebble, no engine arrays) and keeps a contiguous
  // block of them; a bed packed here comes back whole on rank 0 and stays there. The split then
  // sends every pebble to its rank.
  dem::ParticleStore particles;
  if (!packing_path.empty()) {
    const auto packing = io::read_packing_csv(packing_path, io::packing_defaults(config));
    r.packing_hash = io::packing_hash(packing);
    const auto n = packing.size(), ranks = static_cast<std::size_t>(parallel::world_size());
    const auto rank = static_cast<std::size_t>(parallel::world_rank());
    io::add_to_store(packing, particles, n * rank / ranks, n * (rank + 1) / ranks);
    r.summary["packing_file"] = packing_path;
  } else {
    // All ranks pack together (the bed split as the run will be); rank 0 gets it back whole and
    // writes the packing's outputs.
    const auto split_packing = pack_split(config);
    scenario::ProgressReporter pack_progress("pack", options.quiet || !parallel::is_root_rank());
    auto packed = scenario::pack_bed(config, pack_progress, &split_packing);
    if (parallel::is_root_rank()) {
      std::cout << describe_packing(packed) << "\n";
      r.summary["packing_decomposition"] = *split_packing.description;
      write_packing_outputs(options.out_dir, packed, r.summary);
      r.summary["packing_fraction_bulk"] = packed.packing_fraction_bulk;
      r.summary["packing_wall_time_s"] = packed.wall_time_s;
      particles = std::move(packed.particles);
      r.packing_hash = io::packing_hash(particles);
    }
  }
  // The box, the time step and the skin from the whole bed, exactly (parallel/mpi_session).
  const scenario::BedReduction reduce{parallel::all_max, parallel::all_sum};
  auto setup = scenario::make_compression(config, std::move(particles), &reduce);
  r.setup = &setup;
  if (parallel::is_root_rank()) std::cout << setup.timestep_description << "\n";
  r.summary["timestep_s"] = setup.simulation.settings().timestep_s;
  r.summary["timestep"] = setup.timestep_description;
  setup.simulation.reset_springs();  // the springs the evaluation on this rank's part advanced
  split(r, false);
  r.summary["pebbles"] = r.exchange->sum(static_cast<std::uint64_t>(setup.simulation.particles().size()));
  // The forces of the start on the split bed (make_compression computed them on this rank's part
  // alone): the serial run's first forces, bit for bit.
  setup.simulation.recompute_forces();
  const bool vtu = config.output.vtu_snapshots > 0;
  if (parallel::is_root_rank()) r.files = std::make_unique<io::CompressionFiles>(options.out_dir, vtu);
  r.observer = std::make_unique<parallel::ParallelCompressionFiles>(options.out_dir, vtu, r.files.get());
  scenario::ProgressReporter progress("run", options.quiet || !parallel::is_root_rank());
  // The programme starts on the split bed (its first row and snapshot, the guards' first state):
  // every value it reads is reduced exactly over the ranks, as in the run.
  scenario::CompressionRun run(setup, config, *r.observer, progress);
  const int status = drive(run, r);
  if (parallel::is_root_rank() && status == 0) progress.finish(fmt::format("{} steps", run.state().iteration));
  return status;
}

int parallel_resumed_run(const CommonRunOptions& options, const std::string& packing_path, const std::string& resume_dir,
                         std::uint64_t checkpoint_every_steps) {
  const std::filesystem::path dir = resume_dir;
  const std::string path = (dir / io::kCheckpointName).string();
  io::Checkpoint checkpoint = io::read_checkpoint(path);  // every rank reads it: the same checks, the same verdict
  scenario::RunConfig config = resumed_config(checkpoint, options.config_path, path);
  if (!packing_path.empty()) io::check_checkpoint_packing(checkpoint, io::packing_hash(load_packing(packing_path, config)), path);
  if (!options.out_dir.empty() && std::filesystem::path(options.out_dir) != dir)
    throw InputError("run --resume writes into the folder it resumes; leave out --out");
  parallel::on_root_then_share([&] {
    // Temporaries of files being written when the run was killed are incomplete by construction.
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
      if (entry.path().filename().string().find(".tmp.") != std::string::npos) std::filesystem::remove(entry.path(), ec);
  });
  ParallelRun r;
  r.dir = dir;
  r.config = &config;
  r.threads = apply_threads(options);
  r.checkpoint_every_steps = checkpoint_every_steps;
  r.packing_hash = checkpoint.packing_hash;
  r.summary = nlohmann::json::parse(checkpoint.summary_json, nullptr, false);
  if (!r.summary.is_object()) throw InputError(path + ": its summary is not a JSON object");
  r.summary["resumed_at_steps"].push_back(checkpoint.simulation.steps);
  r.summary["threads"] = r.threads;

  const auto& programme = checkpoint.compression;
  if (parallel::is_root_rank())
    std::cout << fmt::format("resuming {} at step {} (simulated time {:.6g} s, {}, {} rows written) on {} {}\n", dir.string(),
                             checkpoint.simulation.steps, checkpoint.simulation.time, programme.phase, programme.result.samples,
                             parallel::world_size(), rank_kind());
  // Every rank read the whole saved bed (a serial run's state, or one gathered from any number of
  // ranks) and makes a Simulation of a block of it, without lists; the split sends every pebble to
  // its rank. A state saved right after pebbles were removed (its rebuild reference still the old
  // size) becomes the whole bed on every rank instead, which then keeps its part.
  const bool distributed = dem::make_list_free(checkpoint.simulation);
  scenario::CompressionSetup setup{
      distributed ? dem::Simulation(parallel::block_of_state(std::move(checkpoint.simulation), parallel::world_rank(),
                                                             parallel::world_size()))
                  : dem::Simulation(std::move(checkpoint.simulation)),
      checkpoint.frame, checkpoint.timestep_description};
  r.setup = &setup;
  const bool vtu = config.output.vtu_snapshots > 0;
  parallel::on_root_then_share([&] {
    r.files = std::make_unique<io::CompressionFiles>(dir, vtu, programme.result.samples, programme.snapshot_times_s);
  });
  r.observer = std::make_unique<parallel::ParallelCompressionFiles>(dir, vtu, r.files.get());
  scenario::ProgressReporter progress("run", options.quiet || !parallel::is_root_rank());
  scenario::CompressionRun run(setup, config, *r.observer, progress, std::move(checkpoint.compression));
  split(r, !distributed);
  const int status = drive(run, r);
  if (parallel::is_root_rank() && status == 0) progress.finish(fmt::format("{} steps", run.state().iteration));
  return status;
}

const char* ranks_summary_key() { return parallel::in_thread_ranks() ? "thread_ranks" : "mpi_ranks"; }
const char* rank_kind() { return parallel::in_thread_ranks() ? "thread ranks" : "MPI ranks"; }

std::unique_ptr<parallel::HaloExchange> split_whole_bed(dem::Simulation& sim, const scenario::ParallelConfig& config) {
  auto exchange = std::make_unique<parallel::HaloExchange>(sim.particles(), sim.domain(), parallel::halo_width(sim, false),
                                                           load_balance(config), grid_request(config));
  sim.redistribute(exchange.get(), true);
  return exchange;
}

parallel::LoadBalance load_balance(const scenario::ParallelConfig& config) {
  parallel::LoadBalance balance;
  balance.by = config.balance == scenario::ParallelConfig::BalanceBy::time ? parallel::LoadBalance::By::time
                                                                            : parallel::LoadBalance::By::count;
  balance.max_imbalance = config.max_imbalance;
  return balance;
}

parallel::GridRequest grid_request(const scenario::ParallelConfig& config) {
  parallel::GridRequest request;
  request.grid = {config.grid_x, config.grid_y, config.grid_z};
  request.split_periodic = config.split_periodic;
  return request;
}

scenario::PackSplit pack_split(const scenario::RunConfig& config) {
  auto request = grid_request(config.parallel);
  if (config.pack.method == scenario::PackMethod::compaction) {
    // The compaction shrinks the periodic y: it stays whole, so x and z take all the ranks.
    const int ranks = parallel::world_size();
    if (request.grid[1] > 1 || (request.grid[0] > 0 && request.grid[2] > 0 && request.grid[0] * request.grid[2] != ranks))
      throw InputError(fmt::format("{}: [parallel] grid_x/grid_y/grid_z = {}/{}/{}: the compaction packing shrinks the periodic y, "
                                   "which cannot be split, so grid_x x grid_z must be the {} ranks (0 = chosen)",
                                   config.source, request.grid[0], request.grid[1], request.grid[2], ranks));
    request.grid[1] = 1;
  }
  scenario::PackSplit split;
  split.make_exchange = [balance = load_balance(config.parallel), request,
                         description = split.description](const dem::Simulation& sim) -> std::unique_ptr<dem::SubdomainExchange> {
    // Every rank holds the whole inserted bed: the same halo width everywhere without a reduction.
    auto exchange = std::make_unique<parallel::HaloExchange>(sim.particles(), sim.domain(), parallel::halo_width(sim, false),
                                                             balance, request);
    *description = exchange->decomposition().describe();
    return exchange;
  };
  split.gather = [](const dem::Simulation& sim) {
    dem::SimulationState local;
    sim.save_state(local);
    return std::move(parallel::gather_state(local).particles);
  };
  return split;
}

}  // namespace pebbledem::cli
