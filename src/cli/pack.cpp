// `pebbledem pack CONFIG --out DIR`: pack the configured bed and write packing.csv.
// `pebbledem pack [CONFIG] --resume DIR` continues a packing from DIR/checkpoint.bin.
#include <omp.h>

#include <csignal>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "cli/command_registry.h"
#include "cli/parallel_run.h"
#include "cli/run_support.h"
#include "common/error.h"
#include "io/atomic_file.h"
#include "io/background_writer.h"
#include "io/checkpoint.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "io/vtu_writer.h"
#include "parallel/communicator.h"
#include "parallel/mpi_session.h"
#include "parallel/state_transfer.h"
#include "scenario/packing.h"

namespace pebbledem::cli {
namespace {

nlohmann::json packing_summary(const scenario::PackResult& p) {
  nlohmann::json j;
  j["pebbles"] = p.particles.size();
  j["bed_height_m"] = p.bed_height_m;
  j["packing_fraction_total"] = p.packing_fraction_total;
  j["packing_fraction_bulk"] = p.packing_fraction_bulk;
  j["compaction_lid_height_m"] = p.lid_height_m;
  j["settled"] = p.settled;
  j["final_kinetic_energy_J"] = p.final_kinetic_energy_J;
  j["steps"] = p.steps;
  j["simulated_time_s"] = p.simulated_time_s;
  j["timestep_s"] = p.timestep_s;
  j["timestep"] = p.timestep_description;
  j["wall_time_s"] = p.wall_time_s;
  j["steps_by_phase"] = {{"compaction", p.compaction_steps}, {"relaxation_under_lid", p.lid_relaxation_steps},
                         {"settling", p.settling_steps}};
  j["neighbor_rebuilds"] = p.rebuilds;
  j["engine_time_s"] = {{"neighbor_search", p.phase_times.neighbor_s}, {"forces", p.phase_times.forces_s},
                        {"integration", p.phase_times.integration_s}};
  j["particle_steps_per_s"] = p.wall_time_s > 0 ? static_cast<double>(p.steps) * static_cast<double>(p.particles.size()) / p.wall_time_s : 0.0;
  j["moduli"] = p.moduli.description;
  j["moduli_truncated_mass"] = p.moduli.truncated_mass;
  j["moduli_realised_mean_Pa"] = p.moduli.realised_mean_Pa;
  j["moduli_class_values_Pa"] = p.moduli.class_values_Pa;
  return j;
}

}  // namespace

std::string describe_packing(const scenario::PackResult& p) {
  return fmt::format("{} pebbles packed: bed height {:.4g} mm, packing fraction {:.4f} (bulk {:.4f}), {} steps, {:.1f} s{}",
                     p.particles.size(), p.bed_height_m * 1e3, p.packing_fraction_total, p.packing_fraction_bulk, p.steps,
                     p.wall_time_s, p.settled ? "" : " (WARNING: kinetic energy did not fall below the threshold)");
}

void write_packing_outputs(const std::filesystem::path& dir, const scenario::PackResult& p, nlohmann::json summary) {
  io::write_packing_csv(dir / "packing.csv", p.particles);
  std::vector<double> E(p.particles.youngs_modulus.begin(), p.particles.youngs_modulus.end());
  io::write_particles_vtu(dir / "packing.vtu", p.particles, {{"youngs_modulus_Pa", E}});
  summary["packing"] = packing_summary(p);
  io::write_file_atomically(dir / "packing_summary.json", summary.dump(2) + "\n");
}

namespace {
CommonRunOptions pack_options;
std::string pack_resume_dir;
std::uint64_t pack_checkpoint_every_steps = 0;

// Checkpoints of a packing: every [output] checkpoint_interval_s of wall time (and every
// --checkpoint-every-steps steps), and on SIGINT or SIGTERM, which then stops it. Split, every rank
// saves its part and rank 0 writes the gathered state, which any number of ranks resumes. Rank 0
// encodes and writes it on an output thread while the packing steps on (io/background_writer.h),
// from a copy refilled at each checkpoint; the one a signal asks for is on disk before the exit.
struct PackCheckpoints {
  std::filesystem::path path;
  const scenario::RunConfig* config = nullptr;
  nlohmann::json summary;
  bool split = false;
  const StopSignalScope* signals = nullptr;
  double next_by_clock = 0;
  std::uint64_t steps_since_save = 0;
  int interrupted_by = 0;
  std::unique_ptr<io::BackgroundWriter> writer;  // rank 0's
  io::RefilledBuffer<io::Checkpoint> checkpoint;

  void save(const dem::Simulation& sim, const scenario::PackingProgress& progress, bool wait) {
    dem::SimulationState local;
    if (split) sim.save_state(local);
    if (split && !parallel::is_root_rank()) {
      parallel::gather_state(local);
      return;
    }
    if (!writer) writer = std::make_unique<io::BackgroundWriter>();
    io::Checkpoint& c = checkpoint.refill(*writer);
    c.config_hash = io::config_hash(*config);
    c.config_text = io::describe_config(*config);
    c.summary_json = summary.dump();
    if (split) c.simulation = parallel::gather_state(local);
    else sim.save_state(c.simulation);  // into the last one's arrays
    c.is_packing = true;
    c.packing = progress;
    writer->submit([path = path, c = checkpoint.share()] { io::write_checkpoint(path, *c); });
    if (wait) writer->drain();
  }

  // Waits for the checkpoint being written; rethrows its error.
  void drain() {
    if (writer) writer->drain();
  }

  // What after_step looks at, after the step that ends at step count `step` with `since_save`
  // steps since the last checkpoint: a checkpoint by steps; the signals and the clock, every
  // kAgreeEvery steps (the ranks agree on them).
  static bool due_by_steps(std::uint64_t since_save) {
    return pack_checkpoint_every_steps > 0 && since_save >= pack_checkpoint_every_steps;
  }
  static bool agreeing(std::uint64_t step) { return step % kAgreeEvery == 0; }
  // Whether after_step may save after the step that ends at step count `step`.
  bool may_act_after(std::uint64_t step) const { return agreeing(step) || due_by_steps(steps_since_save + 1); }

  bool after_step(const dem::Simulation& sim, const scenario::PackingProgress& progress) {
    ++steps_since_save;
    const std::uint64_t step = sim.step_count();
    bool by_clock = false;
    if (agreeing(step)) {
      const double interval = config->output.checkpoint_interval_s;
      int sig = signals->received();
      if (split) sig = static_cast<int>(parallel::all_max(sig));
      if (sig) {
        save(sim, progress, true);
        interrupted_by = sig;
        return true;
      }
      const bool due = interval > 0 && parallel::is_root_rank() && omp_get_wtime() >= next_by_clock;
      by_clock = split ? parallel::all_max(due ? 1.0 : 0.0) > 0 : due;
    }
    if (by_clock || due_by_steps(steps_since_save)) {
      save(sim, progress, false);
      next_by_clock = omp_get_wtime() + config->output.checkpoint_interval_s;
      steps_since_save = 0;
    }
    return false;
  }
};

int pack_command() {
  // Split between thread ranks (--ranks N): every rank packs its sub-domain, as under mpirun.
  if (pack_options.ranks > 1 && !parallel::in_thread_ranks()) return run_on_ranks(pack_options.ranks, pack_command);
  const bool resuming = !pack_resume_dir.empty();
  if (!resuming && (pack_options.config_path.empty() || pack_options.out_dir.empty()))
    throw InputError("pack: give a CONFIG and --out DIR (or --resume DIR to continue a packing)");
  if (resuming && !pack_options.out_dir.empty() && std::filesystem::path(pack_options.out_dir) != std::filesystem::path(pack_resume_dir))
    throw InputError("pack --resume writes into the folder it resumes; leave out --out");
  const std::filesystem::path dir = resuming ? std::filesystem::path(pack_resume_dir) : std::filesystem::path(pack_options.out_dir);
  const std::filesystem::path path = dir / io::kCheckpointName;
  // Under mpirun every rank packs its sub-domain; rank 0 writes the outputs.
  const bool split = parallel::world_size() > 1;
  scenario::PackControl control;
  scenario::RunConfig config;
  nlohmann::json summary;
  if (resuming) {
    // Every rank reads the checkpoint: the same checks, the same verdict, the whole bed on each.
    io::Checkpoint checkpoint = io::read_checkpoint(path);
    config = resumed_config(checkpoint, pack_options.config_path, path.string(), true);
    summary = nlohmann::json::parse(checkpoint.summary_json, nullptr, false);
    if (!summary.is_object()) throw InputError(path.string() + ": its summary is not a JSON object");
    summary["resumed_at_steps"].push_back(checkpoint.simulation.steps);
    control.resume_state = std::move(checkpoint.simulation);
    control.resume = checkpoint.packing;
    parallel::on_root_then_share([&] {
      std::error_code ec;  // temporaries of files being written when the packing was killed
      for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
        if (entry.path().filename().string().find(".tmp.") != std::string::npos) std::filesystem::remove(entry.path(), ec);
    });
    if (parallel::is_root_rank())
      std::cout << fmt::format("resuming the packing in {} at step {} ({}, step {} of it)\n", dir.string(),
                               control.resume_state->steps,
                               control.resume.phase == 0 ? "compaction" : control.resume.phase == 1 ? "relaxation under the lid" : "settling",
                               control.resume.k);
  } else {
    config = io::read_config(pack_options.config_path);
    parallel::on_root_then_share([&] { io::prepare_output_dir(pack_options.out_dir, pack_options.force); });
  }
  const int threads = apply_threads(pack_options);
  if (!resuming) summary = provenance(config, threads);
  summary["threads"] = threads;
  PackCheckpoints checkpoints;
  checkpoints.path = path;
  checkpoints.config = &config;
  checkpoints.summary = summary;
  checkpoints.split = split;
  checkpoints.next_by_clock = omp_get_wtime() + config.output.checkpoint_interval_s;
  control.after_step = [&](const dem::Simulation& sim, const scenario::PackingProgress& progress) {
    return checkpoints.after_step(sim, progress);
  };
  control.may_act_after = [&](std::uint64_t step) { return checkpoints.may_act_after(step); };

  scenario::ProgressReporter progress("pack", pack_options.quiet || !parallel::is_root_rank());
  const scenario::PackSplit split_packing = split ? pack_split(config) : scenario::PackSplit{};
  const auto packed = [&] {
    const StopSignalScope signals;
    checkpoints.signals = &signals;
    return scenario::pack_bed(config, progress, split ? &split_packing : nullptr, &control);
  }();
  checkpoints.drain();  // before the checkpoint is removed, or named in the message below
  if (packed.stopped) {
    const int sig = checkpoints.interrupted_by;
    if (parallel::is_root_rank())
      std::cerr << fmt::format("\ninterrupted by {} at step {}: checkpoint written to {}; resume with: pebbledem pack --resume {}\n",
                               sig == SIGINT ? "SIGINT" : "SIGTERM", packed.steps, path.string(), dir.string());
    return 128 + sig;
  }
  if (!parallel::is_root_rank()) return packed.settled ? 0 : 4;
  if (split) summary[ranks_summary_key()] = parallel::world_size(), summary["decomposition"] = *split_packing.description;
  write_packing_outputs(dir, packed, summary);
  std::error_code ec;
  std::filesystem::remove(path, ec);  // the packing is complete: nothing left to resume
  std::cout << packed.timestep_description << "\n" << packed.moduli.description << "\n" << describe_packing(packed) << "\n"
            << "wrote " << dir.string() << "/packing.csv\n";
  return packed.settled ? 0 : 4;
}

const CommandRegistration pack_registration{
    {"pack", 20,
     [](CLI::App& command) -> std::function<int()> {
       add_common_run_options(command, pack_options);
       // With --resume the config and the folder come from the checkpoint.
       command.get_option("config")->required(false);
       command.get_option("--out")->required(false);
       command.add_option("--resume", pack_resume_dir,
                          "Continue the packing whose checkpoint.bin is in this folder (written every [output] "
                          "checkpoint_interval_s and on SIGINT/SIGTERM)")
           ->check(CLI::ExistingDirectory);
       command.add_option("--checkpoint-every-steps", pack_checkpoint_every_steps, "Also write a checkpoint every N steps")
           ->check(CLI::PositiveNumber);
       return [] { return pack_command(); };
     },
     "Pack a pebble bed (compaction or pouring) and write packing.csv; under mpirun split between the ranks; "
     "checkpointed, resumed with --resume DIR"}};
}  // namespace

}  // namespace pebbledem::cli
