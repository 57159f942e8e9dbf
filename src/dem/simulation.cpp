#include "dem/simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "common/error.h"
#include "common/heap_pages.h"
#include "dem/integrator.h"
#include "dem/pair_orientation.h"
#include "dem/wall_load_sum.h"

namespace pebbledem::dem {
namespace {

// The 21 low bits of v spread to every third bit (bit k to bit 3k).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

// Morton (Z-order) key of a cell: the bits of z, y and x interleaved (z most significant).
std::uint64_t morton_key(std::uint64_t cx, std::uint64_t cy, std::uint64_t cz) {
  return spread_bits(cz) << 2 | spread_bits(cy) << 1 | spread_bits(cx);
}

Simulation::Simulation(ParticleStore particles, Domain domain, std::vector<PlaneWall> walls, SimulationSettings settings)
    : particles_(std::move(particles)), domain_(domain), walls_(std::move(walls)), settings_(settings) {
  compute_forces();  // forces at t = 0 for the first half kick
}

int Simulation::wall_index(const std::string& name) const {
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].name == name) return static_cast<int>(w);
  return -1;
}

bool Simulation::needs_rebuild() const { return force_rebuild_ || rebuild_due(max_displacement2_, walls_); }

bool Simulation::rebuild_due(double max_displacement2, const std::vector<PlaneWall>& walls) const {
  const double skin = settings_.skin_m;
  double wall_moved = 0;
  for (std::size_t w = 0; w < walls.size(); ++w) wall_moved = std::max(wall_moved, std::fabs(walls[w].offset - wall_offset0_[w]));
  double box_changed = 0;
  for (int a = 0; a < 3; ++a)
    if (domain_.periodic[a]) box_changed += std::fabs(domain_.length(a) - length0_[a]);
  const double moved = std::sqrt(max_displacement2);
  // A pair closes by at most twice the largest displacement plus any box change (the affine part
  // of a rescale with a remapped reference as the strain of the pair reach); a pebble and a wall
  // by the displacement plus the wall's travel.
  return 2.0 * moved + box_changed + affine_closing_m_ >= skin || moved + wall_moved >= skin;
}

void Simulation::release_step_scratch() {
  // (Not `= {}`: that assigns an empty initializer list and keeps the capacity.)
  std::vector<double>().swap(pair_constants_.kinematics);
  if (held_undo_.undo) held_undo_.undo->release();
}

void BlockUndo::release() {
  const std::size_t hint = springs_hint;
  *this = BlockUndo{};  // (a moved-in empty vector gives the old one's memory back)
  springs_hint = hint;
}

void Simulation::rebuild_neighbors(bool keep_reference, bool replicated) {
  // First, so that it runs last: the build's scratch freed, its pages go back to the system
  // rather than sit resident under the steps until the next build (common/heap_pages.h).
  const GiveBackFreeHeapPagesAtExit give_back_scratch_pages;
  const double start = omp_get_wtime();
  // The kinematics copy, refilled after the build, and the last block's undo, dead once its
  // block was kept, go first rather than sit under the build's scratch: a list build is the
  // highest moment of a large run's memory (docs/performance.md, "A run's memory, session 26"
  // and "session 27").
  release_step_scratch();
  HistorySnapshot history = pending_history_ ? std::move(*pending_history_)
                                             : take_history_snapshot(particles_, pairs_, wall_contacts_);
  pending_history_.reset();
  particles_.clear_ghosts();
  if (!keep_reference) wrap_into_box(particles_, domain_);
  if (exchange_) {
    // The reference travels with its pebbles, unless it is stale (a state saved right after
    // pebbles were removed: the forced full rebuild that follows sets it afresh).
    const RebuildReference reference{&x0_, &y0_, &z0_};
    const bool reference_matches = x0_.size() == particles_.size();
    exchange_->migrate(particles_, history, keep_reference && reference_matches ? &reference : nullptr, replicated,
                       times_.forces_s + times_.integration_s);
  }
  // The coordinate the pairs are listed by (dem/pair_orientation.h) and the slabs cut along: the
  // pebbles' along the orientation axis at the last fresh build, that is, the reference. A build
  // that keeps it (a restored state, a split, a build for time blocks) then lists every pair the
  // way round the run it continues listed it, and so gives that run's bits; a fresh build takes
  // the positions now, the store's own coordinate (an image's there is its pebble's wherever it
  // is compared: images across the other axes). A kept reference is lengthened for the build by
  // the ghosts' values (a halo copy's from its rank, an image's its pebble's) and cut back after
  // it: no copy of it.
  const int listed_axis = orientation_axis(domain_);
  std::vector<double>& reference = listed_axis == 0 ? x0_ : listed_axis == 1 ? y0_ : z0_;
  const bool listed_by_reference = keep_reference && reference.size() == particles_.size();
  const std::vector<double>& listed_along =
      listed_by_reference ? reference : listed_axis == 0 ? particles_.x : listed_axis == 1 ? particles_.y : particles_.z;
  // Time blocks cut the bed into slabs one list reach thick (that of the build below) and need
  // the pebbles sorted by slab at every build (dem/time_blocks.h).
  slabs_ = SlabLayout{}, slabs_tried_ = false;
  if (blocks_wanted() && particles_.size() > 1) {
    const auto owned_end = particles_.radius.begin() + static_cast<std::ptrdiff_t>(particles_.size());
    const double max_radius = *std::max_element(particles_.radius.begin(), owned_end);
    const double build_skin = settings_.skin_m + (keep_reference ? 2.0 * std::sqrt(max_displacement2_) : 0.0);
    slabs_ = SlabLayout::choose(domain_, 2.0 * max_radius + build_skin);
  }
  // A rebuild that keeps the reference (a restored state, a split) sorts too: a gathered
  // checkpoint comes back in id order, which for a packing's insertion ids is no spatial order,
  // and the next periodic sort may be thousands of steps away (a resumed 1,000,000-pebble run ran
  // at about half its speed).
  if ((slabs_.valid() || ((keep_reference || rebuilds_ % std::max<std::size_t>(1, settings_.sort_every_rebuilds) == 0) &&
                          settings_.sort_every_rebuilds > 0)) &&
      particles_.size() > 1) {
    // Spatial sort: pebbles close in space close in memory, so the force loops hit the cache.
    // Cells in Morton (Z-curve) order: a pebble's neighbours in all three directions stay within
    // a few hundred places of it, where row-major cells put its neighbours above and below a whole
    // layer of the bed away (a 512,000-pebble bed: 34,000 pebbles, megabytes, out of cache). The
    // per-pebble sums go in partner-id order, so the memory order changes no result. With time
    // blocks, by slab first, then in Morton order within each.
    const std::size_t n = particles_.size();
    const double cell = 2.0 * settings_.skin_m + 2.0 * *std::max_element(particles_.radius.begin(), particles_.radius.end());
    std::vector<std::uint64_t> key(n);
    std::vector<std::uint32_t> slab(slabs_.valid() ? n : 0);
    for (std::size_t i = 0; i < n; ++i) {
      const auto cx = static_cast<std::uint64_t>(std::max(0.0, (particles_.x[i] - domain_.lo[0]) / cell + 1.0));
      const auto cy = static_cast<std::uint64_t>(std::max(0.0, (particles_.y[i] - domain_.lo[1]) / cell + 1.0));
      const auto cz = static_cast<std::uint64_t>(std::max(0.0, (particles_.z[i] - domain_.lo[2]) / cell + 1.0));
      key[i] = morton_key(cx, cy, cz);
      if (slabs_.valid()) slab[i] = static_cast<std::uint32_t>(slabs_.slab_of(listed_along[i]));
    }
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    if (slabs_.valid())
      std::stable_sort(order.begin(), order.end(),
                       [&](std::uint32_t a, std::uint32_t b) { return slab[a] != slab[b] ? slab[a] < slab[b] : key[a] < key[b]; });
    else
      std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
    particles_.permute(order);
    if (keep_reference && x0_.size() == n)  // the reference follows its pebbles
      for (std::vector<double>* ref : {&x0_, &y0_, &z0_}) permute_values(*ref, order);
  }
  double cutoff = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) cutoff = std::max(cutoff, 2.0 * particles_.radius[i]);
  if (exchange_) cutoff = exchange_->max(cutoff);  // the same halo width on every rank
  // A rebuild that keeps the reference (a restart, a split) lists the pairs where the pebbles are
  // now, up to m = sqrt(max_displacement2_) from the positions the rebuild criterion measures
  // from: a pair out of reach now may have been in reach there and may close by 2 m more than the
  // skin before the next rebuild. The reach grows by 2 m, so the lists hold every pair the
  // reference's lists held (the extra candidates are apart: exact zeros).
  const double skin = settings_.skin_m + (keep_reference ? 2.0 * std::sqrt(max_displacement2_) : 0.0);
  ghost_offsets_.clear();
  if (exchange_) exchange_->build_halo(particles_, cutoff + skin, ghost_offsets_);
  append_periodic_ghosts(particles_, domain_, cutoff + skin, ghost_offsets_);
  if (listed_by_reference) {
    const std::size_t m = particles_.extended_size();
    reference.resize(m);
    if (exchange_) exchange_->exchange_field(reference, 1);  // the halo copies' from their ranks
    for (std::size_t g = particles_.size(); g < m; ++g)
      if (particles_.owner[g] != g) reference[g] = reference[particles_.owner[g]];  // an image: its pebble's
  }
  search_.build(particles_, domain_, ghost_offsets_, listed_along, walls_, skin, settings_.forces.rolling_friction > 0.0, history,
                pairs_, wall_contacts_);
  if (slabs_.valid()) slabs_.index(particles_, listed_along, pairs_, wall_contacts_);
  if (listed_by_reference) reference.resize(particles_.size());
  if (slabs_.valid()) {  // still: the layout fits this list
    // Auto block length: K slabs within kAutoBlockBytes.
    const double slab_bytes = static_cast<double>(memory_bytes()) / static_cast<double>(slabs_.count);
    const double fit = std::floor(static_cast<double>(SimulationSettings::kAutoBlockBytes) / slab_bytes);
    auto_block_steps_ = static_cast<std::size_t>(std::clamp(fit, 2.0, static_cast<double>(SimulationSettings::kAutoBlockSteps)));
    const double tile = std::floor(static_cast<double>(SimulationSettings::kBlockTileBytes) / slab_bytes);
    block_tile_ = static_cast<std::size_t>(std::clamp(tile, 1.0, static_cast<double>(BlockSchedule::kDefaultTile)));
  }
  force_rebuild_ = false;
  pair_constants_valid_ = false;
  if (keep_reference) {
    times_.neighbor_s += omp_get_wtime() - start;
    return;
  }
  x0_ = std::vector<double>(particles_.x.begin(), particles_.x.begin() + static_cast<std::ptrdiff_t>(particles_.size()));
  y0_ = std::vector<double>(particles_.y.begin(), particles_.y.begin() + static_cast<std::ptrdiff_t>(particles_.size()));
  z0_ = std::vector<double>(particles_.z.begin(), particles_.z.begin() + static_cast<std::ptrdiff_t>(particles_.size()));
  wall_offset0_.resize(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) wall_offset0_[w] = walls_[w].offset;
  for (int a = 0; a < 3; ++a) length0_[a] = domain_.length(a);
  max_displacement2_ = 0;
  affine_closing_m_ = 0, list_reach_m_ = cutoff + skin;
  force_rebuild_ = false;
  pair_constants_valid_ = false;
  ++rebuilds_;
  times_.neighbor_s += omp_get_wtime() - start;
}

void Simulation::compute_forces(double kick_dt, NextDrift* next) {
  held_undo_.expire();  // the forces it writes hold part of the last block's undo (BlockUndo)
  // A step that drifted ahead in a split run refreshed this step's halo and agreed on the
  // displacement at its end.
  bool refreshed = halo_refreshed_ahead_;
  halo_refreshed_ahead_ = false;
  if (max_pending_) {
    // The halo refresh goes out while the ranks agree on the largest displacement (step()); a
    // rebuild, if they decide on one, makes the refresh moot. A forced one (pebbles removed, which
    // every rank of a split run asks for at the same step) skips it: the halo's send lists point at
    // store entries that are gone.
    const double start = omp_get_wtime();
    if (!force_rebuild_) exchange_->refresh_halo(particles_);
    max_displacement2_ = exchange_->end_max();
    max_pending_ = false, refreshed = true;
    times_.neighbor_s += omp_get_wtime() - start;
  }
  const bool rebuild = needs_rebuild();
  if (rebuild) rebuild_neighbors();
  else if (exchange_ && !refreshed) {
    const double start = omp_get_wtime();
    exchange_->refresh_halo(particles_);
    times_.neighbor_s += omp_get_wtime() - start;
  }
  ensure_pair_constants();
  ForcePhaseTimes t;
  // The reference of the displacements, as the rebuild above may just have reset it.
  if (next) next->x0 = x0_.data(), next->y0 = y0_.data(), next->z0 = z0_.data();
  const bool finite = evaluate_forces(particles_, domain_, rebuild ? nullptr : &ghost_offsets_, walls_, settings_.forces,
                                      settings_.timestep_s, pairs_, pair_constants_, wall_contacts_, kick_dt, t, next);
  times_.neighbor_s += t.ghosts_s;
  times_.forces_s += t.contacts_s + t.sums_s;  // the sums carry the fused second half kick
  // The wall loads again, exactly and over all ranks: they steer the loading programme. A split
  // run also agrees on whether every force and velocity is finite in the same message (the
  // programme's guards ask every step; `finite` came with the sums of the force evaluation).
  if (next && exchange_) {
    // The pebbles are already where the next step needs them: the same meeting of the ranks that
    // sums the loads also agrees on the largest displacement and refreshes the halo for it (one
    // meeting for three, SubdomainExchange::sum_max_and_refresh). The next step skips its own.
    local_wall_load_sums(walls_, wall_contacts_, finite, wall_sums_, wall_counts_);
    next->max_displacement2 =
        exchange_->sum_max_and_refresh(wall_sums_, wall_counts_, std::max(max_displacement2_, next->max_displacement2), particles_);
    all_finite_ = wall_loads_from_sums(wall_sums_, wall_counts_, wall_loads_);
    halo_refreshed_ahead_ = true;
    return;
  }
  all_finite_ = sum_wall_loads_exactly(walls_, wall_contacts_, exchange_, wall_loads_, finite);
}

void Simulation::ensure_pair_constants() {
  if (pair_constants_valid_ && pair_constants_.size() == pairs_.size()) return;
  const double start = omp_get_wtime();
  pair_constants_.compute(particles_, pairs_);
  pair_constants_valid_ = true;
  times_.neighbor_s += omp_get_wtime() - start;
}

std::vector<Vec3> Simulation::wall_shear_loads() const {
  return sum_wall_shear_exactly(walls_, wall_contacts_, exchange_);
}

void Simulation::reset_springs() {
  for (auto* v : {&pairs_.shear_x, &pairs_.shear_y, &pairs_.shear_z, &wall_contacts_.shear_x, &wall_contacts_.shear_y,
                  &wall_contacts_.shear_z})
    std::fill(v->begin(), v->end(), 0.0);
  pending_history_.reset();
}

void Simulation::redistribute(SubdomainExchange* exchange, bool replicated) {
  require_settled("Simulation::redistribute");
  exchange_ = exchange;
  // A rebuild the state still owes (pebbles were removed just before it was saved) stays owed.
  const bool owed = force_rebuild_ && x0_.size() != particles_.size();
  rebuild_neighbors(true, replicated);
  force_rebuild_ = owed;
}

void Simulation::require_settled(const char* what) const {
  if (drifted_ahead_)
    throw std::logic_error(std::string(what) + " after a step that drifted ahead (Simulation::StepEnd::next_drifted): the "
                           "pebbles are half a step on; only step() may follow");
  if (begun_)
    throw std::logic_error(std::string(what) + " after Simulation::undo_block: the step is half done; only step() may follow");
}

void Simulation::step(StepEnd end) {
  if (begun_) begun_ = false;  // undo_block left this step begun
  else begin_step();
  finish_step(end);
}

void Simulation::begin_step() {
  const double dt = settings_.timestep_s;
  const double start = omp_get_wtime();
  if (drifted_ahead_) {
    // The last step's sums did this step's kick and drift, with its step length.
    if (dt != drifted_dt_) throw std::logic_error("the time step changed after a step that drifted ahead with the old one");
    max_displacement2_ = std::max(max_displacement2_, drifted_max_displacement2_);
    drifted_ahead_ = false;
  } else {
    max_displacement2_ = kick_drift(particles_, dt, x0_, y0_, z0_, max_displacement2_);
  }
  // All ranks rebuild together: the largest displacement over all of them, agreed on in
  // compute_forces behind the halo refresh (or, after a step that drifted ahead, at its end).
  if (exchange_ && !halo_refreshed_ahead_) exchange_->begin_max(max_displacement2_), max_pending_ = true;
  for (auto& w : walls_) w.offset += w.velocity * dt;
  times_.integration_s += omp_get_wtime() - start;
}

void Simulation::finish_step(StepEnd end) {
  static const bool look_ahead_off = [] {
    const char* v = std::getenv("PEBBLEDEM_NO_LOOK_AHEAD");
    return v && *v && std::string(v) != "0";
  }();
  const double dt = settings_.timestep_s;
  if (end == StepEnd::next_drifted && !look_ahead_off) {
    NextDrift next;
    next.dt = dt;
    compute_forces(dt, &next);  // forces, the second half kick, the next step's kick and drift
    drifted_ahead_ = true, drifted_dt_ = dt, drifted_max_displacement2_ = next.max_displacement2;
  } else {
    compute_forces(dt);  // forces, then the second half kick with them
  }
  time_ += dt;
  ++steps_;
  last_step_in_block_ = false;
}

void Simulation::remove_particles(const std::vector<bool>& remove) {
  require_settled("Simulation::remove_particles");
  // Keep the contact history of the survivors: snapshot it (by ids) while the lists still match
  // the store, then compact the store and rebuild at the next step.
  pending_history_ = take_history_snapshot(particles_, pairs_, wall_contacts_);
  particles_.clear_ghosts();
  std::vector<std::uint32_t> keep;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (!remove[i]) keep.push_back(static_cast<std::uint32_t>(i));
  particles_.permute(keep);
  pairs_ = PairContacts{};
  wall_contacts_ = WallContacts{};
  force_rebuild_ = true;  // the next step rebuilds; survivors keep their forces for its first half kick
}

void Simulation::rescale_periodic_axis(int axis, double new_length, bool affine_reference) {
  require_settled("Simulation::rescale_periodic_axis");
  // The sub-domain boundaries of a split run are fixed in the box's frame (and a split periodic
  // axis ends its sub-domains at the faces): an axis the ranks divide keeps its length. Along an
  // undivided one the rescale is local to each rank (the packing's compaction on several ranks).
  if (exchange_ && exchange_->splits_axis(axis))
    throw SimulationError("a periodic length cannot change along an axis split between MPI ranks");
  const double centre = 0.5 * (domain_.lo[axis] + domain_.hi[axis]);
  const double factor = new_length / domain_.length(axis);
  std::vector<double>& c = axis == 0 ? particles_.x : axis == 1 ? particles_.y : particles_.z;
  std::vector<double>& c0 = axis == 0 ? x0_ : axis == 1 ? y0_ : z0_;
  if (affine_reference && !force_rebuild_ && c0.size() == particles_.size()) {
    // The pebbles' distances to a wall along the axis would change too: not covered here.
    for (const auto& w : walls_) {
      const double along = axis == 0 ? w.normal.x : axis == 1 ? w.normal.y : w.normal.z;
      if (w.active && along != 0.0) throw SimulationError("an affine rescale with a remapped reference along an axis a wall faces");
    }
    // A separation d becomes factor x d: within the reach of the list it changes by at most
    // |1 - factor| x reach (and the reach itself by the same). The reference follows the pebbles,
    // and so does the period the box-change term compares with.
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      c[i] = centre + (c[i] - centre) * factor;
      c0[i] = centre + (c0[i] - centre) * factor;
    }
    affine_closing_m_ += std::fabs(1.0 - factor) * list_reach_m_;
    length0_[axis] *= factor;
    if (factor > 1.0) max_displacement2_ *= factor * factor;  // the displacements so far grow with the remap
  } else {
    double max_d2 = max_displacement2_;
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      c[i] = centre + (c[i] - centre) * factor;
      const double d = c[i] - c0[i];
      max_d2 = std::max(max_d2, d * d);
    }
    max_displacement2_ = max_d2;
  }
  domain_.lo[axis] = centre - 0.5 * new_length;
  domain_.hi[axis] = centre + 0.5 * new_length;
}

namespace {
template <class T>
std::size_t bytes_of(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
template <class C>
std::size_t contact_bytes(const C& c) {
  std::size_t b = 0;
  for (const auto* v : {&c.shear_x, &c.shear_y, &c.shear_z, &c.force_x, &c.force_y, &c.force_z, &c.overlap, &c.arm_x,
                        &c.arm_y, &c.arm_z, &c.roll_x, &c.roll_y, &c.roll_z})
    b += bytes_of(*v);
  if constexpr (std::is_same_v<C, WallContacts>) b += bytes_of(c.normal_force);
  return b + bytes_of(c.gather_start) + bytes_of(c.gather_index);
}
}  // namespace

std::size_t Simulation::memory_bytes() const {
  const ParticleStore& s = particles_;
  std::size_t b = 0;
  for (const auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz, &s.radius, &s.elastic_compliance,
                        &s.shear_compliance, &s.mass, &s.fx, &s.fy, &s.fz, &s.tx, &s.ty, &s.tz, &s.density,
                        &s.youngs_modulus, &s.poisson_ratio, &s.crush_energy, &x0_, &y0_, &z0_,
                        &pair_constants_.sqrt_m_star})
    b += bytes_of(*v);
  b += bytes_of(s.owner) + bytes_of(s.id) + bytes_of(ghost_offsets_);
  b += bytes_of(pair_constants_.first_start) + bytes_of(pair_constants_.kinematics);
  b += contact_bytes(pairs_) + bytes_of(pairs_.first) + bytes_of(pairs_.second);
  b += contact_bytes(wall_contacts_) + bytes_of(wall_contacts_.pebble) + bytes_of(wall_contacts_.wall);
  return b + search_.memory_bytes();
}

}  // namespace pebbledem::dem
