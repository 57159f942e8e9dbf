#pragma once
// Oedometric compression (Van Lew et al. 2015 §4): a top platen placed on the bed moves down at
// constant velocity until its stress reaches max_stress, then back until the stress is gone (one
// cycle); or it holds a target stress under servo control; or the scene simply runs for a time.
// Strain counts from a small seating stress (lab practice) and, in a second column, from first
// contact. Results stream to an observer (the CLI writes files; tests inspect numbers).
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/bed_sample.h"
#include "common/exact_sum.h"
#include "dem/network_stability.h"
#include "dem/simulation.h"
#include "dem/simulation_state.h"
#include "scenario/config.h"
#include "scenario/numerical_guards.h"
#include "scenario/progress.h"
#include "scenario/seating.h"

namespace pebbledem::scenario {

struct CompressionSample {
  analysis::BedSample bed;
  double strain = 0;               // (H_seating - H) / H_seating
  double strain_from_contact = 0;  // (H_contact - H) / H_contact
  double inertial_number = 0;      // (v / H) d sqrt(rho / p) at the platen stress
  std::string phase;               // loading, unloading, holding, running
  double crushed_fraction = 0;     // pebbles crushed during loading / initial pebbles
};

class CompressionObserver {
 public:
  virtual ~CompressionObserver() = default;
  virtual void on_sample(const CompressionSample&) {}
  virtual void on_peak(const dem::Simulation&, const CompressionSample&) {}
  virtual void on_snapshot(const dem::Simulation&, std::size_t /*index*/) {}
  // Whether a copy of the bed handed to an output thread is still held there (a snapshot, the
  // peak's contacts): the run takes plain steps meanwhile, whose bits are a block's, rather than
  // size a block's undo on top of it (CompressionRun::advance).
  virtual bool output_in_flight() const { return false; }
};

struct CompressionResult {
  double bed_height_at_contact_m = 0;
  double bed_height_at_seating_m = 0;
  double peak_stress_Pa = 0;
  double strain_at_peak = 0;
  double strain_at_peak_from_contact = 0;
  // Residual strain: where unloading crosses the seating stress again (the strain origin, as a lab
  // oedometer reads it). Below the seating stress the bed springs back further, through contacts
  // that carried almost nothing on loading; strain_at_unloaded is the value at the end of
  // unloading (stress 1e-4 of the peak or the platen free), for the record.
  double residual_strain = 0;
  double strain_at_unloaded = 0;
  bool residual_recorded = false;
  double max_contact_force_N = 0;   // at peak
  double max_inertial_number = 0;   // loading branch, above the seating stress
  bool reached_peak = false;
  bool unloaded = false;
  CompressionSample peak;
  std::uint64_t steps = 0;
  double simulated_time_s = 0;
  double wall_time_s = 0;
  double particle_steps_per_s = 0;
  std::size_t crushed_pebbles = 0;  // during loading (strength.during_loading != none)
  // The time step over the run: the contact-network check lowers it under load ([time]
  // stability_check_steps) and raises it back, never above the a-priori step.
  double min_timestep_s = 0, max_timestep_s = 0;
  std::uint64_t timestep_changes = 0;
  double min_critical_timestep_s = 0;  // smallest critical step of the loaded network seen (0: never checked)
  std::size_t samples = 0;
  std::size_t snapshots = 0;
};

struct CompressionSetup {
  dem::Simulation simulation;
  analysis::OedometerFrame frame;
  std::string timestep_description;
};

// Reductions over the ranks of a split run whose ranks each hold only part of the bed when it is
// set up (the distributed start of cli/parallel_run.cpp; scenario stays free of MPI).
struct BedReduction {
  std::function<double(double)> max;                                                // largest over ranks
  std::function<void(std::span<ExactSum>, std::span<std::uint64_t>)> sum;           // elementwise, in place
};

// The bed box around a packing, the platen placed on the highest pebble, friction and gravity on.
// With `reduce`, `particles` is this rank's part of the bed: the box, the time step and the skin
// come from the whole bed all the same (the Simulation's first forces are then this part's alone:
// split it and recompute them before stepping).
CompressionSetup make_compression(const RunConfig& config, dem::ParticleStore particles, const BedReduction* reduce = nullptr);

// Everything the loading programme keeps from one step to the next, as plain data, so that a
// checkpoint (io/checkpoint.h) can store it beside the simulation's state.
struct CompressionState {
  // Fixed at the start of the run.
  std::uint64_t start_steps = 0;      // the simulation's step count when the programme began
  std::size_t initial_pebbles = 0;
  double mean_diameter_m = 0, mean_density_kg_m3 = 0;
  double bottom_m = 0;                // bottom wall's z
  double height_at_contact_m = 0;     // platen - bottom at the start
  std::uint64_t sample_every = 1, snapshot_every = 0, max_steps = 0;
  // Progress.
  std::uint64_t iteration = 0;        // steps taken by the programme
  std::string phase;
  double height_at_seating_m = 0;     // 0 until seating (seating.h) is fixed
  double seating_candidate_m = 0;     // the bed height at the upward crossing that may become it (0: none)
  double hold_started_s = -1;
  double last_row_stress_Pa = 0, last_row_z_m = 0;
  std::vector<CompressionSample> before_seating;  // rows held back until their strain is known
  std::vector<std::uint8_t> crushed_by_id;
  std::size_t crushed_count = 0;
  std::vector<double> snapshot_times_s;           // of the snapshots sent to the observer
  double wall_work_J = 0;             // work of the moving walls on the bed (energy guard)
  double initial_energy_J = 0;        // kinetic + available potential energy at the start
  double wall_time_s = 0;             // spent in earlier sessions of a resumed run
  bool finished = false;
  double base_timestep_s = 0;         // the a-priori step the network check never exceeds
  // What the stress called for at the end of the last step, carried out at the end of this one
  // (CompressionRun::step): a bitwise or of CompressionRun's kRowDue, kPeakDue, kUnloadedDue, kHoldEndDue.
  std::uint8_t events_due = 0;
  CompressionResult result;           // as far as it goes
};

// The loading programme as a resumable object: step() advances the simulation one time step and
// reacts (rows, peak, unloading, servo, crushing, snapshots, numerical guards); finish() writes
// the closing row and snapshot and returns the result. A run resumed from a saved state() and
// simulation state continues exactly as the uninterrupted one.
class CompressionRun {
 public:
  // A fresh run: sends the initial snapshot and row to the observer.
  CompressionRun(CompressionSetup& setup, const RunConfig& config, CompressionObserver& observer, ProgressReporter& progress);
  ~CompressionRun() { sim_.forget_block_undo(); }  // the simulation frees block_undo_ at list builds
  CompressionRun(const CompressionRun&) = delete;
  CompressionRun& operator=(const CompressionRun&) = delete;
  // A resumed run, from a state saved at the end of a step().
  CompressionRun(CompressionSetup& setup, const RunConfig& config, CompressionObserver& observer, ProgressReporter& progress,
                 CompressionState state);

  bool finished() const { return state_.finished; }
  // One step of the programme. With StepEnd::next_drifted the caller promises to call step()
  // again without reading or saving anything in between (it may read state()), and the
  // programme lets the simulation look ahead (dem::Simulation::step) wherever it reads nothing
  // either: not after a step that has rows, guards, checks or snapshots due, nor before finishing.
  // A row, the peak, the end of the unloading or of a hold, which the stress decides at the end of
  // a step, are taken at the end of the next (always settled) one, with or without the look-ahead,
  // so that the outputs do not depend on it (a step later: 1e-8 s, a strain of ~1e-9).
  void step(dem::Simulation::StepEnd next = dem::Simulation::StepEnd::settled);
  // At most `max_steps` steps (at least one unless finished), as many calls of step() would take
  // them, the last allowed one with `next` and the others with next_drifted, but in time blocks
  // (dem/time_blocks.h) wherever the programme reads nothing: between its rows, guards, checks
  // and snapshots, and where the stress calls for nothing. A block in which the stress would have
  // called for something (a row, the peak, the seating, the end of the unloading) is taken back
  // and its steps taken one at a time, so the run's outputs are those of plain steps, to the bit.
  // Returns the steps taken. compression_blocks.cpp.
  std::uint64_t advance(std::uint64_t max_steps, dem::Simulation::StepEnd next = dem::Simulation::StepEnd::settled);
  // Blocks taken and taken back so far by advance (not state).
  std::uint64_t blocks_taken_back() const { return blocks_taken_back_; }
  CompressionResult finish();
  static constexpr std::uint8_t kRowDue = 1, kPeakDue = 2, kUnloadedDue = 4, kHoldEndDue = 8;

  const CompressionState& state() const { return state_; }
  // What the progress line shows at platen stress `stress` [Pa]: the whole bed's particle-steps
  // in a split run too (every rank's), so that its rate is the run's, not rank 0's part; less the
  // pebbles crushing removed.
  ProgressState progress_state(double stress) const;
  dem::Simulation& simulation() { return sim_; }
  const analysis::OedometerFrame& frame() const { return frame_; }

  // Called when a numerical guard stops the run, with the last state kept that passed the
  // guards (at most good_state_every steps earlier), before the SimulationError is thrown: a
  // split run's CLI writes it as a checkpoint for inspection. The guards keep that state only
  // after keep_good_states(), to be called right after the construction. Without it they keep
  // none: a serial `pebbledem run` replays the run from its checkpoint to last_passed_guard().
  std::function<void(const dem::SimulationState&, const CompressionState&)> on_guard_failure;
  void keep_good_states();
  // Whether a numerical guard stopped the run (its SimulationError is on its way), and the
  // iteration of the last check of the guards that passed in this process, if any.
  bool guard_failed() const { return guard_failed_; }
  std::optional<std::uint64_t> last_passed_guard() const { return last_passed_guard_; }
  static constexpr std::uint64_t guard_every = 50;
  static constexpr std::uint64_t good_state_every = 200;

 private:
  void constants();
  CompressionSample make_sample() const;
  void emit(CompressionSample sample);
  void handle_crushing();
  void check_guards();
  void complete_good_state();
  void keep_good_state_now();
  void report_progress(double stress);
  void check_network_stability();
  // Whether the contact-network check and the crushing run at the end of step k.
  bool network_check_due(std::uint64_t k) const;
  bool crush_check_due(std::uint64_t k) const;
  // Whether step k's end reads the pebbles (rows, guards, checks, snapshots, the end): it must be settled.
  bool reads_pebbles_after(std::uint64_t k) const;

  dem::Simulation& sim_;
  const analysis::OedometerFrame& frame_;
  const RunConfig& config_;
  CompressionObserver& observer_;
  ProgressReporter& progress_;
  CompressionState state_;
  double start_wall_ = 0;
  // Particle-steps of the whole bed since this process took the run up (a resumed run's progress
  // counts its rate from the resume: ProgressReporter::resumed).
  double particle_steps_ = 0;
  // Derived from the config and the state's constants (not saved).
  double servo_gain_ = 0, max_travel_ = 0, stress_quantum_ = 0, travel_quantum_ = 0;
  GuardLimits limits_;
  // The time blocks of advance(): the undo of the last, and the largest excursion of the platen
  // stress from its start over the last block and that block's steps (the look-ahead to the
  // stress's next threshold).
  dem::BlockUndo block_undo_;
  double stress_excursion_Pa_ = 0;
  std::uint64_t excursion_steps_ = 1;
  std::uint64_t blocks_taken_back_ = 0;
  // What step() does after the simulation's step k; its first part, the particle-steps and the
  // work of the walls from a step's loads and walls (a block's steps too).
  void after_step(std::uint64_t k);
  void account_step(const std::vector<dem::WallLoad>& loads, const std::vector<dem::PlaneWall>& walls);
  // What the platen's stress and position after a step call for: after_step acts on each, and
  // advance takes a block back where an intermediate step's call for any (one predicate for both,
  // so that a block and plain steps cannot disagree). The row's own test (row_called) also comes
  // after a step's row is written, against that row. Then the steps a block may take before the
  // stress is expected to call for something.
  struct StressCalls {
    bool seating = false, over_travel = false, residual = false, peak = false, unloaded = false, row = false;
    SeatingStep seating_step;  // what the stress does to the strain origin, while it is not fixed
    bool any() const { return seating || over_travel || residual || peak || unloaded || row; }
  };
  StressCalls stress_calls(double stress, double platen_z_m, std::size_t platen_contacts) const;
  bool row_called(double stress, double platen_z_m) const;
  std::uint64_t steps_before_stress_calls(double stress) const;
  bool warned_unstable_ = false;  // the user's fixed step was found unstable (warned once)
  dem::NetworkStabilityWorkspace stability_workspace_;  // the network check's buffers, reused
  // The guards' last good state (buffers reused from check to check; none without
  // keep_good_states). A run in one process keeps its
  // pebbles' motion only (ParticleStore::OwnedArrays::motion) and takes their constants from the
  // bed, which keeps them, when the state is handed on or the constants are about to change
  // (complete_good_state). A split run's pebbles move between ranks, so it keeps them whole.
  dem::SimulationState good_sim_;
  CompressionState good_run_;
  bool have_good_ = false, keep_good_state_ = false;
  bool guard_failed_ = false;
  std::optional<std::uint64_t> last_passed_guard_;
};

// The whole programme in one call (tests, study): CompressionRun stepped until finished.
CompressionResult run_compression(CompressionSetup& setup, const RunConfig& config, CompressionObserver& observer,
                                  ProgressReporter& progress);

}  // namespace pebbledem::scenario
