// `pebbledem run CONFIG [--packing FILE] --out DIR`: oedometric compression of a bed (packed first
// when no packing is given), or any small scene from a packing file with `[load] mode = "none"`.
// `pebbledem run [CONFIG] --resume DIR` continues an interrupted run from DIR/checkpoint.bin.
#include <iostream>

#include <fmt/format.h>

#include "cli/checkpointed_run.h"
#include "cli/command_registry.h"
#include "cli/parallel_run.h"
#include "cli/run_support.h"
#include "common/error.h"
#include "io/atomic_file.h"
#include "io/checkpoint.h"
#include "io/compression_outputs.h"
#include "io/config_reader.h"
#include "parallel/communicator.h"
#include "parallel/mpi_session.h"
#include "scenario/compression.h"
#include "scenario/packing.h"

namespace pebbledem::cli {

std::string describe_packing(const scenario::PackResult& p);
void write_packing_outputs(const std::filesystem::path& dir, const scenario::PackResult& p, nlohmann::json summary);

namespace {
CommonRunOptions run_options;
std::string packing_path;
std::string run_resume_dir;
std::uint64_t run_checkpoint_every_steps = 0;

int fresh_run() {
  if (run_options.config_path.empty() || run_options.out_dir.empty())
    throw InputError("run: give a CONFIG and --out DIR (or --resume DIR to continue a run)");
  const auto config = io::read_config(run_options.config_path);
  io::prepare_output_dir(run_options.out_dir, run_options.force);
  const int threads = apply_threads(run_options);
  nlohmann::json summary = provenance(config, threads);
  dem::ParticleStore particles;
  if (!packing_path.empty()) {
    particles = load_packing(packing_path, config);
    summary["packing_file"] = packing_path;
  } else {
    scenario::ProgressReporter pack_progress("pack", run_options.quiet);
    auto packed = scenario::pack_bed(config, pack_progress);
    std::cout << describe_packing(packed) << "\n";
    write_packing_outputs(run_options.out_dir, packed, summary);
    summary["packing_fraction_bulk"] = packed.packing_fraction_bulk;
    summary["packing_wall_time_s"] = packed.wall_time_s;
    particles = std::move(packed.particles);
  }
  const std::uint64_t packing = io::packing_hash(particles);
  auto setup = scenario::make_compression(config, std::move(particles));
  std::cout << setup.timestep_description << "\n";
  summary["timestep_s"] = setup.simulation.settings().timestep_s;
  summary["timestep"] = setup.timestep_description;
  summary["pebbles"] = setup.simulation.particles().size();
  io::CompressionFiles files(run_options.out_dir, config.output.vtu_snapshots > 0);
  scenario::ProgressReporter progress("run", run_options.quiet);
  scenario::CompressionRun run(setup, config, files, progress);
  CheckpointedRunInputs in{run_options.out_dir, &config, &setup, &files, summary, packing, run_checkpoint_every_steps, threads, &progress};
  return drive_checkpointed_run(run, in);
}

int resumed_run() {
  const std::filesystem::path dir = run_resume_dir;
  const std::string path = (dir / io::kCheckpointName).string();
  io::Checkpoint checkpoint = io::read_checkpoint(path);
  scenario::RunConfig config = resumed_config(checkpoint, run_options.config_path, path);
  if (!packing_path.empty()) io::check_checkpoint_packing(checkpoint, io::packing_hash(load_packing(packing_path, config)), path);
  if (!run_options.out_dir.empty() && std::filesystem::path(run_options.out_dir) != dir)
    throw InputError("run --resume writes into the folder it resumes; leave out --out");
  // Temporaries of files being written when the run was killed (AtomicFile: NAME.tmp.PID.N) are
  // incomplete by construction; the resumed run writes those files again.
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) std::filesystem::remove(entry.path(), ec);
  const int threads = apply_threads(run_options);
  nlohmann::json summary = nlohmann::json::parse(checkpoint.summary_json, nullptr, false);
  if (!summary.is_object()) throw InputError(path + ": its summary is not a JSON object");
  auto& resumes = summary["resumed_at_steps"];
  resumes.push_back(checkpoint.simulation.steps);
  summary["threads"] = threads;

  const auto& programme = checkpoint.compression;
  std::cout << fmt::format("resuming {} at step {} (simulated time {:.6g} s, {}, {} rows written)\n", dir.string(),
                           checkpoint.simulation.steps, checkpoint.simulation.time, programme.phase, programme.result.samples);
  scenario::CompressionSetup setup{dem::Simulation(std::move(checkpoint.simulation)), checkpoint.frame,
                                   checkpoint.timestep_description};
  io::CompressionFiles files(dir, config.output.vtu_snapshots > 0, programme.result.samples, programme.snapshot_times_s);
  scenario::ProgressReporter progress("run", run_options.quiet);
  scenario::CompressionRun run(setup, config, files, progress, std::move(checkpoint.compression));
  CheckpointedRunInputs in{dir, &config, &setup, &files, summary, checkpoint.packing_hash, run_checkpoint_every_steps, threads,
                           &progress, true};
  return drive_checkpointed_run(run, in);
}

int run_command() {
  // Started by mpirun on several ranks, or split between thread ranks (--ranks N): the decomposed
  // run (cli/parallel_run.h).
  if (run_options.ranks > 1 && !parallel::in_thread_ranks()) return run_on_ranks(run_options.ranks, run_command);
  if (parallel::world_size() > 1)
    return run_resume_dir.empty() ? parallel_fresh_run(run_options, packing_path, run_checkpoint_every_steps)
                              : parallel_resumed_run(run_options, packing_path, run_resume_dir, run_checkpoint_every_steps);
  return run_resume_dir.empty() ? fresh_run() : resumed_run();
}

const CommandRegistration run_registration{
    {"run", 30,
     [](CLI::App& command) -> std::function<int()> {
       add_common_run_options(command, run_options);
       // With --resume the config and the folder come from the checkpoint.
       command.get_option("config")->required(false);
       command.get_option("--out")->required(false);
       command.add_option("--packing", packing_path,
                          "Packing CSV (id,x_m,y_m,z_m,r_m[,material and velocity columns]); packs the bed when absent")
           ->check(CLI::ExistingFile);
       command.add_option("--resume", run_resume_dir,
                          "Continue the interrupted run in this results folder from its checkpoint.bin (CONFIG, when given, "
                          "must be the run's config; outputs are appended)")
           ->check(CLI::ExistingDirectory);
       command.add_option("--checkpoint-every-steps", run_checkpoint_every_steps,
                          "Also write a checkpoint every N steps (besides [output] checkpoint_interval_s of wall time)");
       return run_command;
     },
     "Compress a bed in an oedometer (or run a scene) and write stress-strain, contacts and snapshots"}};
}  // namespace

}  // namespace pebbledem::cli
