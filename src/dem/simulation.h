#pragma once
// The time loop: velocity Verlet for translation and rotation (as LIGGGHTS nve/sphere), a Verlet
// list rebuilt when the largest displacement could have closed the skin, periodic ghosts refreshed
// every step, and per-contact forces gathered in a fixed order. Knows nothing of files or configs.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "dem/contact_forces.h"
#include "dem/contact_list.h"
#include "dem/domain.h"
#include "dem/neighbor_search.h"
#include "dem/packed_springs.h"
#include "dem/particles.h"
#include "dem/periodic_images.h"
#include "dem/subdomain_exchange.h"
#include "dem/time_blocks.h"
#include "dem/walls.h"

namespace pebbledem::dem {

struct SimulationSettings {
  ForceSettings forces;
  double timestep_s = 1e-8;
  double skin_m = 0.05e-3;
  std::size_t sort_every_rebuilds = 20;  // spatial re-sort of pebbles for cache locality (0: never)
  // Steps per time block of Simulation::advance (dem/time_blocks.h); 1: none, 0: auto (16 on beds
  // that outgrow the caches, Simulation::block_length). Changes only the
  // speed: a block gives the bits of its steps taken one at a time. Blocks need one thread and no
  // split between ranks (otherwise advance takes plain steps), and sort the pebbles by slab at
  // every list build.
  std::size_t time_block_steps = 1;
  static constexpr std::size_t kAutoBlockSteps = 16, kAutoBlockPebbles = 40'000;
  // Auto blocks keep about this many bytes of slabs in cache: a wavefront holds some `steps`
  // slabs at once (docs/performance.md, "Time blocks").
  static constexpr std::size_t kAutoBlockBytes = std::size_t{16} << 20;
  // A wavefront's tile (BlockSchedule) takes as many slabs in a row as fit in this many bytes
  // (1 to BlockSchedule::kDefaultTile): 4 on the paper's bed tiled along y (450 KB slabs), 1 on
  // the 8 x 8 square (2.7 MB slabs).
  static constexpr std::size_t kBlockTileBytes = std::size_t{2} << 20;
};

// Morton (Z-order) key of a cell (the low 21 bits of each index, z most significant): the
// order of the spatial sort.
std::uint64_t morton_key(std::uint64_t cx, std::uint64_t cy, std::uint64_t cz);

struct PhaseTimes {
  double neighbor_s = 0, forces_s = 0, integration_s = 0;
};

struct SimulationState;  // dem/simulation_state.h

// What a time block changes, saved before it (Simulation::advance_block) so that the block can be
// taken back (Simulation::undo_block): the pebbles' positions, velocities and spins, the springs,
// the walls and the clock. The springs (the pairs' and the wall contacts') are kept only where
// they are not zero (a list holds one and a half to three candidates a contact), as their three
// values and a bit for every listed contact (dem/packed_springs.h): some 90-160 B a pebble in
// all (0.1 to 6 MPa), against 240 for every pair's. Reused between blocks (no allocation in the
// time loop once the buffers have grown to the bed's contacts).
//
// Only the positions have copies here. The velocities and spins go where nothing is read during
// a block: the store's forces and torques, which the block's sums keep in their own block and the
// step after a block rewrites before anything reads them (Simulation::step). A block that ends
// settled writes those forces in its last step, so there each slab's velocities and spins move
// first into its entries of the kinematics copy, which nothing reads after the slab's last kernel
// (motion_in_kinematics). 48 B a pebble less than copies of their own, at the highest moment of a
// run to 6 MPa (docs/performance.md, "A run's memory, session 32"). So the undo holds only until
// the next step or block, and with the kinematics copy (Simulation::release_step_scratch frees
// both).
struct BlockUndo {
  std::vector<std::vector<double>> positions;  // x, y, z of the owned pebbles
  bool motion_in_kinematics = false;          // else in the store's forces and torques
  // The pairs' and the wall contacts' springs: a bit a contact for whether it was set, the set
  // ones' values.
  PackedSprings springs, wall_springs;
  std::vector<double> wall_offsets;
  std::vector<WallLoad> wall_loads;
  double time = 0, max_displacement2 = 0, block_accel2 = 0, block_speed2 = 0;
  std::uint64_t steps = 0, blocks = 0, block_steps = 0;
  bool all_finite = true, last_step_in_block = false, valid = false;
  // The springs the last block saved, kept when the buffers are freed: the next block takes room
  // for them (and a sixteenth more) at once. Grown a slab at a time instead, each step up held the
  // old buffer beside its copy, and the last one was the highest moment of a run to 6 MPa
  // (docs/performance.md, "A run's memory, session 28"). A size, not state: no bits depend on it.
  std::size_t springs_hint = 0;
  // Gives every buffer back, keeping springs_hint.
  void release();
};

class Simulation {
 public:
  Simulation(ParticleStore particles, Domain domain, std::vector<PlaneWall> walls, SimulationSettings settings);
  // Checkpoint restart (dem/simulation_state.h): every member that carries state from one step to
  // the next, neighbour lists and last forces included, so that a restored run continues bit for
  // bit as the one that saved it. No force evaluation here: it would advance the tangential springs.
  // A new member that carries state between steps must be added to SimulationState.
  explicit Simulation(SimulationState state);
  void save_state(SimulationState& into) const;
  // save_state's state lent instead of copied: the simulation's arrays are moved into a
  // SimulationState for `use` and moved back after it, also when it throws. `use` may move that
  // state about (into a checkpoint, to be written) but must give it back where it found it,
  // unchanged. A checkpoint the loop waits for then needs no copy of the state (some 230 B a
  // pebble of the run's peak at 64,000 pebbles: docs/performance.md, "A run's memory").
  void lend_state(const std::function<void(SimulationState&)>& use);
  // save_state without the lists: the owned pebbles, the touching contacts' springs as the pending
  // history, the rebuild reference (is_list_free, dem/simulation_state.h): about half the bytes.
  // A Simulation made from it rebuilds the same lists and goes on bit for bit. Where none can be
  // made (the reference of a state right after pebbles were removed) it is save_state's.
  // With ParticleStore::OwnedArrays::motion the pebbles' constants are left out (and kept only
  // where no Simulation is made: ParticleStore::complete_constants before one is).
  void save_list_free_state(SimulationState& into,
                            ParticleStore::OwnedArrays arrays = ParticleStore::OwnedArrays::all) const;

  // One velocity-Verlet step of length settings().timestep_s. With StepEnd::next_drifted (the
  // look-ahead) the step also does the next step's first half kick and drift, fused with its sums
  // a block of pebbles at a time while they are in cache (bed A.1 ~1.1x faster), and the next
  // step() skips them: the same bits as two plain steps. Between the two the pebbles are half a
  // step ahead, and the store's forces and torques are stale (such a step keeps its own in the
  // sums' block: dem/contact_forces.cpp), so nothing may read or change them: the caller promises
  // to call step() next with the same time step, and whatever needs the settled state (save_state, remove_particles,
  // rescale_periodic_axis, recompute_forces, redistribute, analysis::sample_bed and the contact
  // lists of analysis/) throws std::logic_error meanwhile. Wall loads and walls may be read and
  // the walls' velocities changed. PEBBLEDEM_NO_LOOK_AHEAD=1 in the environment makes every step
  // settled (for tests that compare the two).
  enum class StepEnd { settled, next_drifted };
  void step(StepEnd end = StepEnd::settled);
  // `steps` steps, the last ending as `end` and every other as next_drifted (so only step() or
  // advance() may follow unless `end` is settled), in time blocks of settings().time_block_steps
  // steps where they are possible (dem/time_blocks.h), plain steps elsewhere: the same bits as
  // `steps` calls of step(). After it, wall_loads() are those of the last step; level_wall_loads()
  // holds every step's of the last block (the loads of a plain step are not kept there).
  void advance(std::uint64_t steps, StepEnd end = StepEnd::settled);
  const std::vector<std::vector<WallLoad>>& level_wall_loads() const { return level_wall_loads_; }
  // Of the last block, per step: the walls (their offsets) and whether every force and velocity
  // was finite.
  const std::vector<std::vector<PlaneWall>>& level_walls() const { return level_walls_; }
  const std::vector<char>& level_finite() const { return level_finite_; }
  // One block of at most `steps` steps (fewer where the rebuild criterion's look-ahead allows
  // fewer), or one plain step where no block is possible now; returns the steps taken. With
  // `undo`, a block first saves there what it changes, for undo_block. The simulation then frees
  // `undo` before any later list build (a plain step's or the next block's), where it is dead,
  // until forget_block_undo(): its owner calls that before `undo` goes.
  std::uint64_t advance_block(std::uint64_t steps, StepEnd end, BlockUndo* undo = nullptr);
  void forget_block_undo() { held_undo_.undo = nullptr; }
  // Takes back the block advance_block just took with `undo` (before any step or release of the
  // step scratch: the undo holds only until then, BlockUndo): the simulation is again at the
  // start of its first step, whose first half (kick and drift, the walls' travel, a list build)
  // is done; the next step() does its second half, and the steps go on as plain steps would.
  // Until that step(), whatever needs the settled state throws std::logic_error (as after a
  // look-ahead step).
  void undo_block(BlockUndo& undo);
  // Frees what no later step reads: the force evaluation's scratch (the kernel's kinematics copy,
  // 96 B a pebble, which every step fills afresh) and the undo advance_block was last given,
  // dead once its block was kept. For the moments between steps that allocate the most (a
  // network check, a snapshot's copy); a list build does it itself.
  void release_step_scratch();
  // The steps a block would take now (settings().time_block_steps, or for 0, "auto", none below
  // 40,000 pebbles and above as many as keep `steps` slabs within kAutoBlockBytes, 2 to 16)
  // where blocks are possible at all (one thread, no split between ranks); 1 where not.
  std::size_t block_length() const;
  // Steps taken inside time blocks so far, and the blocks (not state).
  std::uint64_t block_step_count() const { return block_steps_; }
  std::uint64_t block_count() const { return blocks_; }
  // Whether the last step drifted ahead (see step()).
  bool drifted_ahead() const { return drifted_ahead_; }
  // Throws std::logic_error naming `what` if the last step drifted ahead.
  void require_settled(const char* what) const;

  // Affine rescale of a periodic axis to `new_length` about its centre: positions move with the
  // box (as LAMMPS fix deform remap x). Used by the compaction of the packing.
  // With `affine_reference`, the rebuild reference is remapped with the pebbles, so that the
  // affine motion counts as the strain it is (a listed pair's separation changes by at most
  // |1 - factor| x the list's reach) rather than as displacement plus the whole change of the
  // period; far fewer rebuilds for a long axis, the same physics (not the same bits: list
  // rebuilds wrap pebbles into the box). Refused for an axis a wall's normal has a part along.
  void rescale_periodic_axis(int axis, double new_length, bool affine_reference = false);

  ParticleStore& particles() { return particles_; }
  const ParticleStore& particles() const { return particles_; }
  Domain& domain() { return domain_; }
  const Domain& domain() const { return domain_; }
  std::vector<PlaneWall>& walls() { return walls_; }
  const std::vector<PlaneWall>& walls() const { return walls_; }
  SimulationSettings& settings() { return settings_; }
  const SimulationSettings& settings() const { return settings_; }
  // Each wall's normal load and contact count from the last force evaluation, summed exactly.
  const std::vector<WallLoad>& wall_loads() const { return wall_loads_; }
  // Each wall's tangential load from the last force evaluation [N], summed exactly now (not every
  // step: nothing steers on it). Collective in a split run: every rank calls it at once.
  std::vector<Vec3> wall_shear_loads() const;
  const PairContacts& pair_contacts() const { return pairs_; }
  const WallContacts& wall_contacts() const { return wall_contacts_; }
  // Index of a wall by name, or -1.
  int wall_index(const std::string& name) const;

  double time() const { return time_; }
  std::uint64_t step_count() const { return steps_; }
  std::uint64_t rebuild_count() const { return rebuilds_; }
  const PhaseTimes& phase_times() const { return times_; }
  // Bytes held by the engine's arrays (capacity, not size): pebbles, contact lists, derived
  // per-pair terms, the search grid and the rebuild reference. For memory budgets (bench).
  std::size_t memory_bytes() const;

  // Removes the owned pebbles flagged in `remove` (indexed like the store); the others keep their
  // ids and contact history.
  void remove_particles(const std::vector<bool>& remove);
  // Forces a neighbour-list rebuild at the next step (after pebbles or walls were changed by hand).
  void invalidate_neighbors() { force_rebuild_ = true; }
  // Recomputes the forces now (rebuilding the lists if needed), so that the next step's first half
  // kick uses them: after walls or pebbles were moved by hand. Advances the tangential springs by
  // one step's slip, as the force evaluation at construction does.
  void recompute_forces() { require_settled("Simulation::recompute_forces"), compute_forces(0.0); }
  // Sets every tangential spring back to zero, as before the first force evaluation. A distributed
  // start needs it: construction evaluated the forces on one rank's part of the bed (advancing the
  // springs of the pairs inside it), and the evaluation after the split advances them once more.
  void reset_springs();
  // Restores time and step count (checkpoint restart).
  void set_clock(double time, std::uint64_t steps) { time_ = time, steps_ = steps; }

  // Splits the bed between MPI ranks (src/parallel/): from now on this Simulation holds one rank's
  // sub-domain and `exchange` (which must outlive it) supplies halos, migration and reductions.
  // With `replicated`, every rank holds the whole bed now (a fresh start, a gathered checkpoint)
  // and keeps its own part. With a null exchange, only the lists are rebuilt (a state saved
  // without them). Either way the lists are rebuilt now, without wrapping periodic positions and
  // keeping the rebuild reference, so the run goes on exactly as it would have.
  void redistribute(SubdomainExchange* exchange, bool replicated);
  SubdomainExchange* exchange() const { return exchange_; }
  // Whether every force and velocity was finite after the last step (on every rank of a split run).
  bool all_forces_finite() const { return all_finite_; }

 private:
  // What save_state, save_list_free_state and lend_state take alike: all but the pebbles, the
  // lists, the history and the rebuild reference (which lend_state moves rather than copies).
  void save_state_besides_lists(SimulationState& into) const;
  // keep_reference: a rebuild of the lists only (redistribute), see there.
  void rebuild_neighbors(bool keep_reference = false, bool replicated = false);
  // Forces of the current positions; with kick_dt > 0 also the second half kick of a step of
  // that length (fused with the sums of the forces).
  void compute_forces(double kick_dt = 0.0, NextDrift* next = nullptr);
  bool needs_rebuild() const;
  // The displacement criterion for a largest squared displacement and wall positions.
  bool rebuild_due(double max_displacement2, const std::vector<PlaneWall>& walls) const;
  // step() in two halves: the first half kick and drift (or the look-ahead's) and the walls'
  // travel; then the force evaluation with the second half kick (and the look-ahead).
  void begin_step();
  void finish_step(StepEnd end);
  // dem/simulation_blocks.cpp: a block of up to `steps` steps begun with begin_step(); returns
  // the steps taken (a plain step, 1, where no block is possible now).
  bool blocks_wanted() const;
  std::uint64_t try_block(std::uint64_t steps, StepEnd end, BlockUndo* undo = nullptr);
  void run_block(std::size_t levels, StepEnd end, BlockUndo* undo);
  // Levels of a block that the rebuild criterion allows from here, at most `want`, with the
  // largest |v|^2 `speed2` and |F|^2 / m^2 `accel2` (0 where none is possible).
  std::size_t affordable_levels(std::size_t want, double speed2, double accel2) const;
  // The per-pair material terms, computed again if the lists changed.
  void ensure_pair_constants();

  ParticleStore particles_;
  Domain domain_;
  std::vector<PlaneWall> walls_;
  SimulationSettings settings_;
  PairContacts pairs_;
  WallContacts wall_contacts_;
  NeighborSearch search_;
  // Derived from the pair list and the pebbles, not state (so not in SimulationState): recomputed
  // after every rebuild and after a restore.
  PairConstants pair_constants_;
  bool pair_constants_valid_ = false;
  std::vector<ImageOffset> ghost_offsets_;
  std::vector<WallLoad> wall_loads_;
  std::optional<HistorySnapshot> pending_history_;
  // Reference state at the last rebuild, for the displacement criterion.
  std::vector<double> x0_, y0_, z0_;
  std::vector<double> wall_offset0_;
  std::array<double, 3> length0_{};
  double max_displacement2_ = 0;
  // Affine rescales with a remapped reference since the last rebuild: the most a listed pair's
  // separation has closed through them, and the pair reach (cutoff + skin) of the last build.
  double affine_closing_m_ = 0, list_reach_m_ = 0;
  bool force_rebuild_ = true;
  double time_ = 0;
  std::uint64_t steps_ = 0, rebuilds_ = 0;
  PhaseTimes times_;
  SubdomainExchange* exchange_ = nullptr;  // not state: a decomposed run attaches it
  bool max_pending_ = false;               // a reduction of the displacement in flight (step -> compute_forces)
  bool all_finite_ = true;
  // The look-ahead (step()): not state, a checkpoint is never taken between the two steps.
  bool drifted_ahead_ = false;
  double drifted_dt_ = 0, drifted_max_displacement2_ = 0;
  // Of a split run's look-ahead: the halo is already refreshed for the next step, and the wall
  // sums' buffers of that step end (kept: no allocation in the time loop).
  bool halo_refreshed_ahead_ = false;
  std::vector<ExactSum> wall_sums_;
  std::vector<std::uint64_t> wall_counts_;
  // Time blocks (dem/time_blocks.h): not state, made again at every list build.
  SlabLayout slabs_;
  bool slabs_tried_ = false;  // a build since the last list build was made for the slabs
  std::size_t auto_block_steps_ = SimulationSettings::kAutoBlockSteps;  // from the last layout
  std::size_t block_tile_ = 1;                                          // slabs a tile, likewise
  bool last_step_in_block_ = false;
  bool begun_ = false;  // undo_block left the step's first half done
  // The undo advance_block was last given, freed before a list build; a copy of the simulation
  // does not hold it (its owner forgets only the original).
  struct HeldUndo {
    BlockUndo* undo = nullptr;
    // The held undo can no longer be taken: a force evaluation (every step has one) or another
    // block writes the forces or the kinematics copy that hold part of it (BlockUndo). Called by
    // compute_forces, try_block and advance_block.
    void expire() const {
      if (undo) undo->valid = false;
    }
    HeldUndo() = default;
    HeldUndo(const HeldUndo&) {}
    HeldUndo& operator=(const HeldUndo&) {
      undo = nullptr;
      return *this;
    }
  } held_undo_;
  double block_accel2_ = 0, block_speed2_ = 0;  // the last block's largest |F|^2 / m^2, last |v|^2
  std::vector<std::vector<WallLoad>> level_wall_loads_;
  std::vector<std::vector<PlaneWall>> level_walls_;
  mutable std::vector<PlaneWall> lookahead_walls_;  // affordable_levels' scratch
  std::vector<std::vector<double>> level_wall_terms_;
  std::vector<std::vector<ExactSum>> level_sums_;
  std::vector<std::vector<std::uint64_t>> level_counts_;
  std::vector<double> level_max_displacement2_;
  std::vector<char> level_finite_;
  std::vector<char> slab_staged_;  // run_block: the slab's first step (its copies) is taken
  std::uint64_t blocks_ = 0, block_steps_ = 0;
};

}  // namespace pebbledem::dem
