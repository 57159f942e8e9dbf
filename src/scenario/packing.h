#pragma once
// Packing the paper's bed (physics-notes 5.4). Two methods:
//  - compaction (Van Lew's): random insertion, without overlap, into the box with its periodic y
//    extent expanded; no gravity, no friction, a lid at the height that gives the target packing
//    fraction; the y extent shrinks (affine remap, as LIGGGHTS fix deform) to its final value and
//    the bed relaxes; then the lid goes, friction and gravity come on, and the bed relaxes until its
//    kinetic energy has died away.
//  - pour: random insertion into a tall box, gravity and friction from the start, settle.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "dem/particles.h"
#include "dem/simulation.h"
#include "dem/simulation_state.h"
#include "scenario/config.h"
#include "scenario/pebble_properties.h"
#include "scenario/progress.h"

namespace pebbledem::scenario {

struct PackResult {
  dem::ParticleStore particles;
  double bed_height_m = 0;            // top of the highest pebble
  double packing_fraction_total = 0;  // pebble volume / (area x bed height)
  double packing_fraction_bulk = 0;   // in the slab 2 d above the bottom to 2 d below the top
  double lid_height_m = 0;            // compaction: the lid height of the target fraction
  std::uint64_t steps = 0;
  double simulated_time_s = 0;
  double wall_time_s = 0;
  double timestep_s = 0;
  std::string timestep_description;
  double final_kinetic_energy_J = 0;
  bool settled = false;               // kinetic energy fell below the threshold
  // Where the steps and the time went: compaction (the y extent shrinking), relaxation under the
  // lid, settling under gravity with friction; the engine's phases and its list rebuilds.
  std::uint64_t compaction_steps = 0, lid_relaxation_steps = 0, settling_steps = 0;
  std::uint64_t rebuilds = 0;
  dem::PhaseTimes phase_times;
  ModulusAssignment moduli;
  bool stopped = false;               // stopped by PackControl::after_step (no particles then)
};

// Where a packing stands between two steps: with the Simulation's state, all a checkpoint needs
// to continue it bit for bit (io/checkpoint.h).
struct PackingProgress {
  enum Phase : std::uint32_t { compaction = 0, relaxation_under_lid = 1, settling = 2 };
  std::uint32_t phase = compaction;
  std::uint64_t k = 0;                 // steps done in the phase
  std::uint64_t compaction_steps = 0;  // the step counts of the phases behind it
  std::uint64_t lid_relaxation_steps = 0;
  double lid_height_m = 0;             // where the lid stood when it was released
  double y_start_m = 0;                // the periodic y extent the compaction shrinks from
  double wall_time_s_before = 0;       // wall time of the sessions before this one
  std::string timestep_description;
};

// Checkpoints and resumption of a packing (`pebbledem pack`, cli/pack.cpp).
struct PackControl {
  // To resume: the whole bed's state (every rank's, in a split packing) and where it stood.
  std::optional<dem::SimulationState> resume_state;
  PackingProgress resume;
  // Called after every step but a phase's last, on every rank; returning true stops the packing
  // there (PackResult::stopped).
  std::function<bool(const dem::Simulation&, const PackingProgress&)> after_step;
  // Whether after_step may save or stop after the step that takes the simulation's step count to
  // `step_count`: those steps end settled, the others may look ahead (dem::Simulation::step).
  // Unset, with after_step set: no step looks ahead.
  std::function<bool(std::uint64_t step_count)> may_act_after;
};

// A packing split between MPI ranks (the CLI's `mpirun -np N pebbledem pack`; scenario stays free of
// MPI). Every rank inserts the whole bed identically (the same seeded streams), then
// `make_exchange` splits it; the dynamics run decomposed, every decision (the lid, the kinetic
// energy checks) on values reduced exactly over the ranks, so the packing has the serial one's
// bits; at the end `gather` returns the whole bed on rank 0 (empty elsewhere). The compaction
// rescales the periodic y, so the exchange must not split y for it.
struct PackSplit {
  std::function<std::unique_ptr<dem::SubdomainExchange>(const dem::Simulation&)> make_exchange;
  std::function<dem::ParticleStore(const dem::Simulation&)> gather;
  std::shared_ptr<std::string> description = std::make_shared<std::string>();  // the split, once made
};

// Creates the pebbles (radii, moduli, W from the config's distributions and seed) and packs them;
// split between ranks when `split` is given (the result's particles then on rank 0 only); resumed
// from, and checkpointed through, `control` when given.
PackResult pack_bed(const RunConfig& config, ProgressReporter& progress, const PackSplit* split = nullptr,
                    PackControl* control = nullptr);

// Random sequential insertion without overlap into [lo, hi] (periodic along y when periodic_y),
// each pebble's centre at least its radius inside non-periodic bounds. Throws SimulationError when
// the volume is too dense to place all pebbles.
void insert_without_overlap(dem::ParticleStore& particles, const std::vector<double>& radii, const double lo[3],
                            const double hi[3], bool periodic_x, bool periodic_y, stats::RandomStream& random);

// Packing fractions of a settled bed on a bottom at z = 0 of the given cross-section area.
void measure_packing(const dem::ParticleStore& particles, double area_m2, double& height, double& total, double& bulk);

}  // namespace pebbledem::scenario
