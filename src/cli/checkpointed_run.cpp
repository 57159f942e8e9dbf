#include "cli/checkpointed_run.h"

#include <omp.h>

#include <algorithm>
#include <csignal>
#include <iostream>
#include <optional>

#include <fmt/format.h>

#include "cli/run_support.h"
#include "common/error.h"
#include "io/checkpoint.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "scenario/packing.h"

namespace pebbledem::cli {
namespace {

// Wall-clock checks cost a clock read; do them every few steps only.
constexpr std::uint64_t kClockEvery = 100;  // a multiple of the guards' 50 steps: even time blocks between

// A checkpoint's header and programme, its wall time counted up to now: all but the simulation's state.
void fill_checkpoint(io::Checkpoint& c, const CheckpointedRunInputs& in, const scenario::CompressionState& programme,
                     double session_start) {
  c.config_hash = io::config_hash(*in.config);
  c.packing_hash = in.packing_hash;
  c.config_text = io::describe_config(*in.config);
  c.summary_json = in.summary.dump();
  c.frame = in.setup->frame;
  c.timestep_description = in.setup->timestep_description;
  c.compression = programme;
  c.compression.wall_time_s += omp_get_wtime() - session_start;
}

// Writes `checkpoint` with the simulation's own state, lent for the write (dem::Simulation::lend_state).
void write_lent_state(dem::Simulation& sim, io::Checkpoint& checkpoint, const std::filesystem::path& path) {
  sim.lend_state([&](dem::SimulationState& state) {
    std::swap(checkpoint.simulation, state);
    try {
      io::write_checkpoint(path, checkpoint);
    } catch (...) {
      std::swap(checkpoint.simulation, state);
      throw;
    }
    std::swap(checkpoint.simulation, state);
  });
}

// After a numerical guard stopped `failed`: the last state that passed the guards, found again by
// replaying the run from its checkpoint (a fresh run writes one of its start), is written as the
// checkpoint and as state_before_failure.csv. A serial run keeps no copy of that state while it
// steps: the copy was some 250 B a pebble of a run's peak (docs/performance.md, "A run's memory,
// session 26"). The replay takes at most the time since the last checkpoint, and the same bits
// come back: a run resumed from a checkpoint goes on bit for bit.
void leave_last_good_state(const scenario::CompressionRun& failed, CheckpointedRunInputs& in, const std::filesystem::path& path,
                           double session_start) {
  const std::optional<std::uint64_t> good = failed.last_passed_guard();
  if (!good || !std::filesystem::exists(path)) return;  // no check passed in this process: nothing to leave
  // The failed state is of no use, and the replay needs as much memory again: it goes first.
  {
    dem::Simulation& sim = in.setup->simulation;
    sim = dem::Simulation(dem::ParticleStore{}, sim.domain(), {}, sim.settings());
  }
  io::Checkpoint source = io::read_checkpoint(path);
  scenario::CompressionSetup setup{dem::Simulation(std::move(source.simulation)), source.frame, source.timestep_description};
  const std::uint64_t from = source.compression.iteration;
  scenario::CompressionObserver no_outputs;
  scenario::ProgressReporter progress("replay", !in.progress || in.progress->quiet());
  progress.mute_warnings();  // the run printed them as it took these steps
  scenario::CompressionRun replay(setup, *in.config, no_outputs, progress, std::move(source.compression));
  if (from < *good) {
    std::cerr << fmt::format("replaying iterations {} to {} from {} for the last state that passed the guards\n", from, *good,
                             path.string());
    while (replay.state().iteration < *good) replay.advance(*good - replay.state().iteration, dem::Simulation::StepEnd::settled);
    io::Checkpoint checkpoint;
    fill_checkpoint(checkpoint, in, replay.state(), session_start);
    write_lent_state(setup.simulation, checkpoint, path);
  }  // else the checkpoint is already the last state saved before the failure (one by steps, after the last check)
  dem::ParticleStore store = setup.simulation.particles();
  store.clear_ghosts();
  io::write_packing_csv(in.dir / "state_before_failure.csv", store);
  std::cerr << fmt::format("the last state that passed the guards (step {}) is in {} and state_before_failure.csv\n",
                           setup.simulation.step_count(), path.string());
}

}  // namespace

int drive_checkpointed_run(scenario::CompressionRun& run, CheckpointedRunInputs& in) {
  const std::filesystem::path path = in.dir / io::kCheckpointName;
  const double session_start = omp_get_wtime();
  // Checkpoints are written by the loop itself, once every output queued before them and the rows
  // they count are on disk (CompressionFiles::write_after_rows, then the writer drained). The
  // run's own state is lent for the write (dem::Simulation::lend_state), not copied. A copy for
  // the output thread would let the loop step on while it is written, but a fresh copy costs the
  // loop its page faults anyway (0.48 s a checkpoint at 512,000 pebbles against 0.91 s for the
  // write here: bench/output_cost.sh) and it was the largest peak of a run with checkpoints
  // (about 230 B a pebble at 64,000 pebbles); checkpoints are minutes apart (600 s by default).
  // docs/performance-output.md, session 25.
  const auto drain_outputs = [&] {
    in.files->write_after_rows([] {});
    in.files->writer().drain();
  };
  const auto save = [&](const scenario::CompressionState& programme) {
    drain_outputs();
    io::Checkpoint checkpoint;
    fill_checkpoint(checkpoint, in, programme, session_start);
    write_lent_state(in.setup->simulation, checkpoint, path);
  };
  // SIGINT and SIGTERM checkpoint and stop the run while it steps; caught from before the first
  // checkpoint is written, so that a signal that comes once the file is there (as a user or a
  // scheduler sees it) finds the handler in place, not the default action (no message). The
  // default action is back for the run's last outputs.
  std::optional<StopSignalScope> signals;
  signals.emplace();
  // The start of a fresh run as its first checkpoint: where a guard's failure replays from
  // (leave_last_good_state). A resumed run has the checkpoint it resumed from.
  if (!in.resumed) save(run.state());

  const double interval = in.config->output.checkpoint_interval_s;
  double next_checkpoint = omp_get_wtime() + interval;
  try {
    // After step k: a checkpoint by the step count, a look at the clock. The look-ahead
    // (dem::Simulation::step) but before the steps either may follow.
    const auto due_by_steps = [&](std::uint64_t k) { return in.checkpoint_every_steps > 0 && k % in.checkpoint_every_steps == 0; };
    const auto clock_read = [&](std::uint64_t k) { return interval > 0 && k % kClockEvery == 0; };
    const auto may_save_after = [&](std::uint64_t k) { return due_by_steps(k) || clock_read(k); };
    while (!run.finished()) {
      // Up to the next step after which a checkpoint may be taken, which ends settled.
      const std::uint64_t k0 = run.state().iteration;
      std::uint64_t to = k0 + 1;
      while (!may_save_after(to) && to - k0 < 4096) ++to;
      run.advance(to - k0, dem::Simulation::StepEnd::settled);
      if (const int sig = signals->received()) {
        if (run.simulation().drifted_ahead()) run.step();  // one step more, settled, to save
        save(run.state());
        std::cerr << fmt::format("\ninterrupted by {} at step {}: checkpoint written to {}; resume with: pebbledem run --resume {}\n",
                                 sig == SIGINT ? "SIGINT" : "SIGTERM", run.simulation().step_count(), path.string(),
                                 in.dir.string());
        return 128 + sig;
      }
      const std::uint64_t k = run.state().iteration;
      const bool by_clock = clock_read(k) && omp_get_wtime() >= next_checkpoint;
      if ((due_by_steps(k) || by_clock) && !run.finished()) {
        save(run.state());
        next_checkpoint = omp_get_wtime() + interval;
      }
    }
  } catch (const SimulationError&) {
    if (run.guard_failed()) {
      try {
        drain_outputs();
        leave_last_good_state(run, in, path, session_start);
      } catch (const std::exception& e) {  // the guard's message is the one the user needs
        std::cerr << "the last state that passed the guards could not be written: " << e.what() << "\n";
      }
    }
    throw;
  }
  signals.reset();

  const auto result = run.finish();
  auto& sim = in.setup->simulation;
  double height = 0, total = 0, bulk = 0;
  scenario::measure_packing(sim.particles(), in.setup->frame.area_m2, height, total, bulk);
  in.summary["final_packing_fraction_bulk"] = bulk;
  // The process's peak so far (that of the last session of a resumed run): docs/performance.md,
  // "A run's memory".
  const double peak_rss = peak_rss_bytes();
  in.summary["peak_rss_bytes"] = peak_rss;
  in.summary["peak_rss_bytes_per_pebble"] = peak_rss / static_cast<double>(std::max<std::size_t>(1, sim.particles().size()));
  in.files->finish(sim, result, in.summary);
  if (in.progress) in.progress->finish(fmt::format("{} steps, {:.3g} particle-steps/s", result.steps, result.particle_steps_per_s));
  std::error_code ec;
  std::filesystem::remove(path, ec);  // the outputs are complete: nothing left to resume

  std::cout << fmt::format("bed height at seating {:.4g} mm (first contact {:.4g} mm)\n", result.bed_height_at_seating_m * 1e3,
                           result.bed_height_at_contact_m * 1e3);
  const auto& config = *in.config;
  if (config.load.mode == scenario::LoadMode::cycle) {
    std::cout << fmt::format("strain at {:.3g} MPa: {:.3f} % (from first contact {:.3f} %), residual strain {:.3f} % (at the seating stress; {:.3f} % fully unloaded)\n",
                             result.peak_stress_Pa / 1e6, 100 * result.strain_at_peak, 100 * result.strain_at_peak_from_contact,
                             100 * result.residual_strain, 100 * result.strain_at_unloaded);
    std::cout << fmt::format("max contact force at peak {:.3g} N\n", result.max_contact_force_N);
  }
  std::cout << fmt::format("inertial number (max on loading above seating) {:.2e}: {}\n", result.max_inertial_number,
                           result.max_inertial_number < 1e-3 ? "quasi-static" : "NOT quasi-static (I >= 1e-3): lower the platen speed");
  if (result.timestep_changes > 0)
    std::cout << fmt::format("time step {:.3g} to {:.3g} s: lowered under load {} times by the contact-network check "
                             "(smallest critical step {:.3g} s; docs/physics.md)\n",
                             result.min_timestep_s, result.max_timestep_s, result.timestep_changes, result.min_critical_timestep_s);
  std::cout << fmt::format("{} steps in {:.1f} s: {:.3g} particle-steps/s on {} threads\n", result.steps, result.wall_time_s,
                           result.particle_steps_per_s, in.threads);
  std::cout << "wrote " << in.dir.string() << "/{stress_strain.csv,contacts_at_peak.csv,summary.json,particles.csv,...}\n";
  return config.load.mode == scenario::LoadMode::cycle && !(result.reached_peak && result.unloaded) ? 4 : 0;
}

}  // namespace pebbledem::cli
