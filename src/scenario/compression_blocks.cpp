// CompressionRun::advance: the loading programme over time blocks (dem/time_blocks.h).
//
// Between two steps after which the programme reads the bed (rows, guards, checks, snapshots:
// reads_pebbles_after), what it does at each step depends only on the platen's load and
// position: the work of the walls, and what the stress calls for (a row, the peak, the seating,
// the end of the unloading). A block takes those steps at once and gives every step's wall loads
// (dem::Simulation::level_wall_loads); the programme goes through them in order. Where the stress
// of a step inside the block would have called for something, the step after it had to be a
// settled one that reads the bed, so the block is taken back (dem::Simulation::undo_block) and its
// steps are taken one at a time: the outputs are those of plain steps, to the bit. A look-ahead at
// the stress's next threshold keeps that rare.
#include <algorithm>
#include <cmath>

#include "scenario/bed_geometry.h"
#include "scenario/compression.h"

namespace pebbledem::scenario {

CompressionRun::StressCalls CompressionRun::stress_calls(double stress, double platen_z_m, std::size_t platen_contacts) const {
  const CompressionState& st = state_;
  const LoadConfig& load = config_.load;
  StressCalls calls;
  if (load.mode == LoadMode::none || frame_.platen < 0) return calls;
  const double h = platen_z_m - st.bottom_m;
  if (st.height_at_seating_m <= 0) {
    calls.seating_step = seating_step(stress, h, st.seating_candidate_m, load.seating_stress_Pa, load.seating_confirm_factor);
    calls.seating = calls.seating_step.changes;
  }
  calls.over_travel = st.height_at_contact_m - h > max_travel_;
  if (load.mode == LoadMode::cycle) {
    calls.residual = st.phase == "unloading" && !st.result.residual_recorded && stress <= load.seating_stress_Pa;
    calls.peak = st.phase == "loading" && stress >= load.max_stress_Pa;
    calls.unloaded = st.phase == "unloading" && (stress <= 1e-4 * load.max_stress_Pa || platen_contacts == 0);
  }
  calls.row = row_called(stress, platen_z_m);
  return calls;
}

// Rows come at even steps of stress or of platen travel, whichever comes first, so that the curve
// is resolved however stiff the bed turns out to be (capped by a step interval: sample_every).
bool CompressionRun::row_called(double stress, double platen_z_m) const {
  const CompressionState& st = state_;
  return std::fabs(stress - st.last_row_stress_Pa) >= stress_quantum_ || std::fabs(platen_z_m - st.last_row_z_m) >= travel_quantum_;
}

std::uint64_t CompressionRun::steps_before_stress_calls(double stress) const {
  const CompressionState& st = state_;
  const LoadConfig& load = config_.load;
  if (load.mode == LoadMode::none || frame_.platen < 0) return UINT64_MAX;
  // The nearest threshold of the stress, at twice the largest excursion of the stress from its
  // start seen over the last block, per step of that block (the stress of a small bed jitters
  // from step to step by more than it drifts over a block: the excursion, not the steps'
  // changes, is what reaches a threshold).
  double room = stress_quantum_ - std::fabs(stress - st.last_row_stress_Pa);
  if (st.height_at_seating_m <= 0) {
    if (st.seating_candidate_m <= 0) room = std::min(room, load.seating_stress_Pa - stress);  // a crossing
    else room = std::min({room, stress - load.seating_stress_Pa, load.seating_confirm_factor * load.seating_stress_Pa - stress});  // back below, or fixed
  }
  if (load.mode == LoadMode::cycle && st.phase == "loading") room = std::min(room, load.max_stress_Pa - stress);
  if (load.mode == LoadMode::cycle && st.phase == "unloading") {
    room = std::min(room, stress - 1e-4 * load.max_stress_Pa);
    if (!st.result.residual_recorded) room = std::min(room, stress - load.seating_stress_Pa);
  }
  std::uint64_t steps = UINT64_MAX;
  if (stress_excursion_Pa_ > 0) {
    const double ratio = room / (2.0 * stress_excursion_Pa_);
    steps = ratio >= 1.0 ? UINT64_MAX : static_cast<std::uint64_t>(std::max(0.0, std::floor(ratio * static_cast<double>(excursion_steps_))));
  }
  // The travel to the next row, at the platen's speed (exact but for rounding: the check of the
  // block's steps has the last word).
  const dem::PlaneWall& platen = sim_.walls()[static_cast<std::size_t>(frame_.platen)];
  const double per_step = std::fabs(platen.velocity) * sim_.settings().timestep_s;
  if (per_step > 0) {
    const double travel = std::fabs(platen_z(platen) - st.last_row_z_m);
    steps = std::min(steps, static_cast<std::uint64_t>(std::max(0.0, std::floor((travel_quantum_ - travel) / per_step))));
  }
  return steps;
}

std::uint64_t CompressionRun::advance(std::uint64_t max_steps, dem::Simulation::StepEnd next) {
  using StepEnd = dem::Simulation::StepEnd;
  CompressionState& st = state_;
  if (st.finished || max_steps == 0) return 0;
  const auto plain = [&] {
    step(max_steps == 1 ? next : StepEnd::next_drifted);
    return std::uint64_t{1};
  };
  const std::size_t length = sim_.block_length();
  // The servo steers the platen at every step; events due are taken by a settled step. While an
  // output thread still holds a copy of the bed, plain steps: a block's undo (some 100-140 B a
  // pebble) held with that copy was the highest moment of a 64,000-pebble run's memory
  // (docs/performance.md, "A run's memory, session 27"). They cost about half as much again a
  // step out of cache, for the few steps that a snapshot takes to write (some 20 ms at 64,000
  // pebbles), a few times a run.
  if (length < 2 || config_.load.mode == LoadMode::servo || st.events_due != 0 || observer_.output_in_flight())
    return plain();
  // The steps up to the next one after which the programme reads the bed (a block may end with it).
  const std::uint64_t k = st.iteration;
  std::uint64_t m = 1;
  while (m < max_steps && m < 64 * length && !reads_pebbles_after(k + m)) ++m;
  // Even blocks over them (50 steps between guards: 17, 17, 16 rather than 16, 16, 16, 2), and
  // none past the step where the stress is expected to call for something.
  const std::uint64_t blocks = (m + length - 1) / length;
  const double stress_before = platen_stress(sim_.wall_loads(), frame_);
  const std::uint64_t quiet_steps = steps_before_stress_calls(stress_before);  // UINT64_MAX: the stress calls for nothing
  std::uint64_t steps = std::min<std::uint64_t>((m + blocks - 1) / blocks, quiet_steps == UINT64_MAX ? quiet_steps : quiet_steps + 1);
  if (steps < 2) return plain();
  const bool reads = steps == m && reads_pebbles_after(k + m);
  const StepEnd end = reads ? StepEnd::settled : steps == max_steps ? next : StepEnd::next_drifted;
  const std::uint64_t taken = sim_.advance_block(steps, end, &block_undo_);
  if (taken == 1) {  // a plain step (no block possible now)
    ++st.iteration;
    after_step(k + 1);
    return 1;
  }
  // The block's steps but its last, in order: the first whose stress calls for something (or
  // whose forces are not finite) means a settled step after it, which the block did not take.
  const auto& loads = sim_.level_wall_loads();
  const auto& walls = sim_.level_walls();
  const auto platen = static_cast<std::size_t>(std::max(0, frame_.platen));
  double excursion = 0;
  std::uint64_t calls = taken;
  for (std::uint64_t j = 0; j < taken; ++j) {
    const double stress = platen_stress(loads[j], frame_);
    excursion = std::max(excursion, std::fabs(stress - stress_before));
    if (j + 1 == taken) break;
    const double z = frame_.platen >= 0 ? platen_z(walls[j][platen]) : 0.0;
    if (!sim_.level_finite()[j] || stress_calls(stress, z, frame_.platen >= 0 ? loads[j][platen].contacts : 1).any()) {
      calls = j;
      break;
    }
  }
  stress_excursion_Pa_ = excursion, excursion_steps_ = taken;
  if (calls < taken) {
    // Back to the block's start, then its steps one at a time up to the one that calls.
    sim_.undo_block(block_undo_);
    ++blocks_taken_back_;
    for (std::uint64_t j = 0; j <= calls; ++j) step(StepEnd::next_drifted);
    return calls + 1;
  }
  // What after_step does at a step that reads nothing and calls for nothing, for all but the
  // last; after_step itself for the last (the simulation is at its end).
  for (std::uint64_t j = 0; j + 1 < taken; ++j) {
    ++st.iteration;
    account_step(loads[j], walls[j]);
    if (st.iteration % 500 == 0) report_progress(platen_stress(loads[j], frame_));
  }
  ++st.iteration;
  after_step(k + taken);
  return taken;
}

}  // namespace pebbledem::scenario
