// Simulation::advance: steps in time blocks (dem/time_blocks.h) where they are possible.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include "common/error.h"
#include "dem/integrator.h"
#include "dem/kinematics_staging.h"
#include "dem/simulation.h"
#include "dem/wall_forces.h"
#include "dem/wall_load_sum.h"

namespace pebbledem::dem {
namespace {

// A block looks ahead with the largest speed and acceleration of its start times this: the
// pebbles of a bed under quasi-static load change both by far less within a block, and a block
// that moved them farther than the criterion allowed is reported (run_block), never silently taken.
constexpr double kMargin = 4.0;

// The largest |v|^2 of owned pebbles [begin, end).
double max_speed2(const ParticleStore& s, std::size_t begin, std::size_t end) {
  double v2 = 0;
  for (std::size_t p = begin; p < end; ++p) v2 = std::max(v2, s.vx[p] * s.vx[p] + s.vy[p] * s.vy[p] + s.vz[p] * s.vz[p]);
  return v2;
}

// The largest |F|^2 / m^2 of the owned pebbles from the store's forces.
double max_accel2(const ParticleStore& s) {
  double a2 = 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const double im = inverse_mass(s.mass[p]);
    a2 = std::max(a2, (s.fx[p] * s.fx[p] + s.fy[p] * s.fy[p] + s.fz[p] * s.fz[p]) * (im * im));
  }
  return a2;
}

}  // namespace

std::size_t Simulation::block_length() const {
  if (exchange_ != nullptr || omp_get_max_threads() != 1) return 1;
  // This list's layout failed (a box too short for three slabs, a pair across two): plain steps,
  // with their look-ahead, until the next build tries again.
  if (slabs_tried_ && !slabs_.valid()) return 1;
  if (settings_.time_block_steps == 0)
    return particles_.size() >= SimulationSettings::kAutoBlockPebbles ? auto_block_steps_ : 1;
  return settings_.time_block_steps;
}

bool Simulation::blocks_wanted() const { return block_length() > 1; }

void Simulation::advance(std::uint64_t steps, StepEnd end) {
  while (steps > 0) {
    const StepEnd last = steps == 1 ? end : StepEnd::next_drifted;
    const std::uint64_t want = std::min<std::uint64_t>(steps, block_length());
    if (want < 2 || begun_) {
      step(last);
      --steps;
      continue;
    }
    steps -= try_block(want, want == steps ? end : StepEnd::next_drifted);
  }
}

std::size_t Simulation::affordable_levels(std::size_t want, double speed2, double accel2) const {
  if (!slabs_.valid()) return 0;
  const double dt = settings_.timestep_s, speed = kMargin * std::sqrt(speed2), accel = kMargin * std::sqrt(accel2);
  // The criterion at the block's last level with every pebble having moved as fast as the margins
  // allow since (the walls move as they will: at their velocities).
  std::vector<PlaneWall>& walls = lookahead_walls_;  // kept: no allocation in the time loop
  walls = walls_;
  for (std::size_t levels = want; levels >= 2; --levels) {
    const double ahead = static_cast<double>(levels - 1) * dt;
    for (std::size_t w = 0; w < walls.size(); ++w) walls[w].offset = walls_[w].offset + ahead * walls_[w].velocity;
    const double moved = std::sqrt(max_displacement2_) + speed * ahead + 0.5 * accel * ahead * ahead;
    if (!rebuild_due(moved * moved, walls)) return levels;
  }
  return 0;
}

std::uint64_t Simulation::advance_block(std::uint64_t steps, StepEnd end, BlockUndo* undo) {
  held_undo_.expire();  // (the one held before, if another)
  if (undo) undo->valid = false, held_undo_.undo = undo;
  const std::uint64_t want = std::min<std::uint64_t>(steps, block_length());
  if (want < 2 || begun_) {
    step(steps == 1 ? end : StepEnd::next_drifted);
    return 1;
  }
  return try_block(want, want == steps ? end : StepEnd::next_drifted, undo);
}

namespace {
// Sizes the undo's copies of `from` (n values each); run_block fills them slab by slab.
template <class T>
void size_copies(std::vector<std::vector<T>>& into, std::initializer_list<const std::vector<T>*> from, std::size_t n) {
  into.resize(from.size());
  for (auto& copy : into) copy.resize(n);
}
// Copies values [begin, end) of `from` into the undo's copies.
template <class T>
void save_range(std::vector<std::vector<T>>& into, std::initializer_list<const std::vector<T>*> from, std::size_t begin,
                std::size_t end) {
  std::size_t k = 0;
  for (const auto* v : from) std::copy(v->begin() + static_cast<std::ptrdiff_t>(begin), v->begin() + static_cast<std::ptrdiff_t>(end),
                                       into[k++].begin() + static_cast<std::ptrdiff_t>(begin));
}
template <class T>
void restore_from(const std::vector<std::vector<T>>& from, std::initializer_list<std::vector<T>*> into) {
  std::size_t k = 0;
  for (auto* v : into) std::copy(from[k].begin(), from[k].end(), v->begin()), ++k;
}

// The undo's velocities and spins (BlockUndo): in the store's forces and torques during a block,
// in slots 0-5 of the kinematics copy's entries (kStagedValues a pebble) for a block that ended
// settled.
void copy_motion(ParticleStore& s, std::size_t p0, std::size_t p1, bool into_loads) {
  std::vector<double>* motion[] = {&s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz};
  std::vector<double>* loads[] = {&s.fx, &s.fy, &s.fz, &s.tx, &s.ty, &s.tz};
  for (std::size_t a = 0; a < 6; ++a) {
    const std::vector<double>& from = into_loads ? *motion[a] : *loads[a];
    std::vector<double>& into = into_loads ? *loads[a] : *motion[a];
    std::copy(from.begin() + static_cast<std::ptrdiff_t>(p0), from.begin() + static_cast<std::ptrdiff_t>(p1),
              into.begin() + static_cast<std::ptrdiff_t>(p0));
  }
}
void motion_loads_into_kinematics(const ParticleStore& s, std::size_t p0, std::size_t p1, double* kin) {
  for (std::size_t p = p0; p < p1; ++p) {
    double* e = kin + kStagedValues * p;
    e[0] = s.fx[p], e[1] = s.fy[p], e[2] = s.fz[p], e[3] = s.tx[p], e[4] = s.ty[p], e[5] = s.tz[p];
  }
}
void motion_from_kinematics(ParticleStore& s, const double* kin) {
  for (std::size_t p = 0; p < s.size(); ++p) {
    const double* e = kin + kStagedValues * p;
    s.vx[p] = e[0], s.vy[p] = e[1], s.vz[p] = e[2], s.wx[p] = e[3], s.wy[p] = e[4], s.wz[p] = e[5];
  }
}
}  // namespace

void Simulation::undo_block(BlockUndo& u) {
  if (!u.valid) throw std::logic_error("Simulation::undo_block without a block to take back");
  ParticleStore& s = particles_;
  restore_from(u.positions, {&s.x, &s.y, &s.z});
  if (u.motion_in_kinematics) {
    if (pair_constants_.kinematics.empty()) throw std::logic_error("Simulation::undo_block after the kinematics copy was freed");
    motion_from_kinematics(s, KinematicsCopy::aligned(pair_constants_.kinematics, s.extended_size()));
  } else {
    copy_motion(s, 0, s.size(), false);  // the forces and torques, now stale, are rewritten by the next step()
  }
  u.springs.restore(pairs_);
  u.wall_springs.restore(wall_contacts_);
  for (std::size_t w = 0; w < walls_.size(); ++w) walls_[w].offset = u.wall_offsets[w];
  wall_loads_ = u.wall_loads;
  time_ = u.time, max_displacement2_ = u.max_displacement2, block_accel2_ = u.block_accel2, block_speed2_ = u.block_speed2;
  steps_ = u.steps, blocks_ = u.blocks, block_steps_ = u.block_steps;
  all_finite_ = u.all_finite, last_step_in_block_ = u.last_step_in_block;
  drifted_ahead_ = false, begun_ = true, u.valid = false;
}

std::uint64_t Simulation::try_block(std::uint64_t steps, StepEnd end, BlockUndo* undo) {
  held_undo_.expire();  // a block rewrites the forces and the kinematics copy
  // The acceleration to look ahead with: the store's forces after a settled step, the last
  // block's own after one that drifted ahead; after a plain step that drifted ahead, none (that
  // step's forces were not kept), and a settled step first.
  double accel2 = -1;
  if (!drifted_ahead_) accel2 = max_accel2(particles_);
  else if (last_step_in_block_) accel2 = block_accel2_;
  // The speed likewise: the last block's sums took it while its slabs were in cache (the
  // speeds at a block's end are those after this first half); otherwise a pass of its own.
  const bool speed_known = drifted_ahead_ && last_step_in_block_;
  begin_step();
  if (needs_rebuild()) {
    // (The last block's undo, dead, goes first: rebuild_neighbors.) This block sizes its own
    // after the build.
    rebuild_neighbors();
  } else if (!slabs_.valid() && !slabs_tried_) {
    // Blocks were asked for after the last build (or it was made on several threads): the lists
    // again, sorted by slab, as a split run makes them (keeping the reference and the positions
    // unwrapped: the same bits as without), once until the next build.
    rebuild_neighbors(true);
  }
  slabs_tried_ = true;
  const double speed2 = speed_known ? block_speed2_ : max_speed2(particles_, 0, particles_.size());
  const std::size_t levels = accel2 < 0 ? 0 : affordable_levels(static_cast<std::size_t>(steps), speed2, accel2);
  if (levels < 2) {
    // Settled (steps >= 2: it is not the last): the next block looks ahead from its forces.
    finish_step(StepEnd::settled);
    return 1;
  }
  ensure_pair_constants();
  if (undo) {
    // The start of the block's first step, its first half done: what undo_block goes back to. The
    // pebbles and springs are copied slab by slab as the block reaches them (run_block).
    ParticleStore& p = particles_;
    size_copies(undo->positions, {&p.x, &p.y, &p.z}, p.size());
    undo->motion_in_kinematics = levels == steps && end == StepEnd::settled;  // run_block's end
    undo->springs.start(pairs_.size());
    // Room for the last block's springs and a sixteenth more, taken while the buffers are empty
    // (no copy), where they hold less than those and a thirty-second: after they were freed, or
    // once the springs have grown by half the margin. Not at every block whose count grew a
    // little: that mapped and faulted in fresh pages at every block (10 % of a 64,000-pebble
    // run's time). Nor only once the springs outgrow the room: a block then grows it a slab at a
    // time, the old buffer beside its copy. (Room reserved is not resident until written.)
    const std::size_t hint = undo->springs_hint, room = hint + hint / 16, low = hint + hint / 32;
    if (undo->springs.capacity() < low) undo->springs.reserve(room);
    undo->wall_springs.start(wall_contacts_.size());
    undo->wall_offsets.resize(walls_.size());
    for (std::size_t w = 0; w < walls_.size(); ++w) undo->wall_offsets[w] = walls_[w].offset;
    undo->wall_loads = wall_loads_;
    undo->time = time_, undo->max_displacement2 = max_displacement2_, undo->block_accel2 = block_accel2_;
    undo->block_speed2 = block_speed2_;
    undo->steps = steps_, undo->blocks = blocks_, undo->block_steps = block_steps_;
    undo->all_finite = all_finite_, undo->last_step_in_block = last_step_in_block_, undo->valid = true;
  }
  run_block(levels, levels == steps ? end : StepEnd::next_drifted, undo);
  if (undo) undo->springs_hint = undo->springs.size();
  return levels;
}

void Simulation::run_block(std::size_t levels, StepEnd end, BlockUndo* undo) {
  const double start = omp_get_wtime();
  const double dt = settings_.timestep_s;
  ParticleStore& s = particles_;
  const std::size_t m = s.extended_size(), n_walls = walls_.size();
  // The walls of every step of the block, moved as step() moves them (level 0 is this step's).
  level_walls_.resize(levels), level_wall_terms_.resize(levels);
  level_sums_.resize(levels), level_counts_.resize(levels), level_wall_loads_.resize(levels);
  for (std::size_t k = 0; k < levels; ++k) {
    level_walls_[k] = k == 0 ? walls_ : level_walls_[k - 1];
    if (k > 0)
      for (auto& w : level_walls_[k]) w.offset += w.velocity * dt;
    fill_wall_terms(level_walls_[k], level_wall_terms_[k]);
    level_sums_[k].assign(n_walls, ExactSum{});
    level_counts_[k].assign(n_walls + 1, 0);
  }
  level_max_displacement2_.assign(levels + 1, 0.0);
  level_finite_.assign(levels, 1);
  // The block's first step of a slab, taken as the wavefront first reaches it (by its own kernel
  // or that of the slab below) rather than in passes over the bed before the block, so that a bed larger
  // than the caches is read from memory once a block, not two or three times, and the kernel
  // reads a copy just written, in cache (docs/performance-levers.md):
  // - the kernel's copy of the slab's entries and images (refreshed first, as evaluate_forces
  //   does; right after a list build they are already current, the same values);
  // - the undo's copy of its pebbles' positions, their velocities and spins put in the store's
  //   forces and torques (BlockUndo: the step's second half overwrites those before anything
  //   reads them, its first half, done, has used them, and after a look-ahead step nothing may),
  //   the springs of its pairs as first and its wall contacts' springs (the lists are in slab
  //   order: SlabLayout::index).
  // A slab's kernel comes before its own sums can drift it on or its own kernel change its
  // springs, so each copy is of the block's start.
  double* kin = KinematicsCopy::aligned(pair_constants_.kinematics, m);
  const std::uint32_t* first_start = pair_constants_.first_start.data();
  // The kernel's copy of a slab's pebbles and images, its images refreshed first.
  const auto copy_slab = [&](std::size_t slab, std::size_t p0, std::size_t p1) {
    const std::uint32_t* g = slabs_.ghosts.data() + slabs_.ghost_start[slab];
    const std::size_t images = slabs_.ghost_start[slab + 1] - slabs_.ghost_start[slab];
    refresh_ghost_list(s, domain_, ghost_offsets_, g, images);
    fill_kinematics_range(s, p0, p1, kin);
    fill_kinematics_entries(s, g, images, kin);
  };
  slab_staged_.assign(slabs_.count, 0);
  const auto stage_first_step = [&](std::size_t slab) {
    if (slab_staged_[slab]) return;
    slab_staged_[slab] = 1;
    const std::size_t p0 = slabs_.pebble_start[slab], p1 = slabs_.pebble_start[slab + 1];
    if (undo) {
      save_range(undo->positions, {&s.x, &s.y, &s.z}, p0, p1);
      copy_motion(s, p0, p1, true);
      undo->springs.save(pairs_, first_start[p0], first_start[p1]);
      const std::size_t w0 = wall_contacts_.gather_start[p0], w1 = wall_contacts_.gather_start[p1];
      undo->wall_springs.save(wall_contacts_, w0, w1);
    }
    copy_slab(slab, p0, p1);
  };
  const ForceSettings& forces = settings_.forces;
  double accel2 = 0, speed2 = 0;  // the block's largest |F|^2 / m^2 and last |v|^2, for the next one
  NextDrift next;
  next.dt = dt, next.x0 = x0_.data(), next.y0 = y0_.data(), next.z0 = z0_.data();

  const auto kernel = [&](std::size_t slab, std::size_t k) {
    if (k == 0) {
      // Its pairs read its own entries and those of the slab above (SlabLayout::index checked it).
      stage_first_step(slab);
      if (const std::size_t above = slab_above(slab, slabs_.count, slabs_.ring); above < slabs_.count) stage_first_step(above);
    }
    const std::size_t p0 = slabs_.pebble_start[slab], p1 = slabs_.pebble_start[slab + 1];
    pair_forces_range(first_start[p0], first_start[p1], s, kin, forces, dt, pairs_, pair_constants_, 0);
    const std::size_t w0 = wall_contacts_.gather_start[p0], w1 = wall_contacts_.gather_start[p1];
    compute_wall_contacts(w0, w1, s, level_walls_[k], level_wall_terms_[k], forces, dt, wall_contacts_);
    add_wall_load_terms(level_walls_[k], wall_contacts_, w0, w1, level_sums_[k], level_counts_[k]);
  };
  const auto sums = [&](std::size_t slab, std::size_t k) {
    const std::size_t p0 = slabs_.pebble_start[slab], p1 = slabs_.pebble_start[slab + 1];
    const bool drift = k + 1 < levels || end == StepEnd::next_drifted;
    // These sums write the store's forces: the undo's velocities and spins there move out first,
    // into the slab's own entries of the copy (its kernels of this step, and the slab below's,
    // which read them, are done: BlockSchedule::can_sum).
    if (!drift && undo) motion_loads_into_kinematics(s, p0, p1, kin);
    double check = 0;
    const double max_d2 = sum_forces_range(p0, p1, s, pairs_, wall_contacts_, pair_constants_, forces, dt,
                                           drift ? &next : nullptr, false, check, &accel2);
    level_max_displacement2_[k + 1] = std::max(level_max_displacement2_[k + 1], max_d2);
    if (k + 1 == levels) speed2 = std::max(speed2, max_speed2(s, p0, p1));  // for the next block
    if (!std::isfinite(check)) level_finite_[k] = 0;
    if (k + 1 == levels) return;
    // The slab has drifted to the next step: its copies and images follow.
    copy_slab(slab, p0, p1);
  };
  BlockSchedule(slabs_.count, slabs_.ring, levels, block_tile_).run(kernel, sums);

  // Every step of the block must have passed the rebuild criterion that plain steps check: the
  // look-ahead of affordable_levels promised it.
  double max_d2 = max_displacement2_;
  for (std::size_t k = 1; k < levels; ++k) {
    max_d2 = std::max(max_d2, level_max_displacement2_[k]);
    if (rebuild_due(max_d2, level_walls_[k]))
      throw SimulationError("a time block's pebbles moved farther than its look-ahead allowed (at step " +
                            std::to_string(steps_ + k + 1) + "); set time_block_steps = 1 for this run");
  }
  max_displacement2_ = max_d2;
  for (std::size_t w = 0; w < n_walls; ++w) walls_[w].offset = level_walls_[levels - 1][w].offset;
  bool finite = true;
  for (std::size_t k = 0; k < levels; ++k) {
    if (!level_finite_[k]) level_counts_[k][n_walls] = 1;
    finite = wall_loads_from_sums(level_sums_[k], level_counts_[k], level_wall_loads_[k]) && finite;
  }
  wall_loads_ = level_wall_loads_[levels - 1];
  all_finite_ = finite;
  if (end == StepEnd::next_drifted) {
    drifted_ahead_ = true, drifted_dt_ = dt, drifted_max_displacement2_ = level_max_displacement2_[levels];
  }
  for (std::size_t k = 0; k < levels; ++k) time_ += dt;  // as step() adds it, step by step
  steps_ += levels, block_steps_ += levels, ++blocks_;
  block_accel2_ = accel2, block_speed2_ = speed2, last_step_in_block_ = true;
  times_.forces_s += omp_get_wtime() - start;
}

}  // namespace pebbledem::dem
