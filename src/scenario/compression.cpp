#include "scenario/compression.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "common/error.h"
#include "dem/network_stability.h"
#include "dem/periodic_images.h"
#include "dem/timestep.h"
#include "analysis/crush_prediction.h"
#include "physics/damping.h"
#include "scenario/bed_geometry.h"

namespace pebbledem::scenario {

CompressionSetup make_compression(const RunConfig& config, dem::ParticleStore particles, const BedReduction* reduce) {
  double top = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) top = std::max(top, particles.z[i] + particles.radius[i]);
  if (reduce) top = reduce->max(top);
  BedBox box = make_bed_box(config, top, config.bed.half_width_y_m, config.load.mode != LoadMode::none);
  dem::SimulationSettings settings;
  settings.forces.friction = config.contact.friction;
  settings.forces.damping_factor = physics::damping_factor(config.contact.restitution);
  settings.forces.limit_force = config.contact.limit_force;
  settings.forces.rolling_friction = config.contact.rolling_friction;
  settings.forces.gravity_z = -config.time.gravity_m_s2;
  auto estimate = dem::estimate_timestep(particles, box.walls, config.time.safety_factor, 1.0);
  if (reduce) {
    estimate.rayleigh_s = -reduce->max(-estimate.rayleigh_s), estimate.hertz_s = -reduce->max(-estimate.hertz_s);
    estimate.choose();
  }
  settings.timestep_s = config.time.timestep_s > 0 ? config.time.timestep_s : estimate.chosen_s;
  // The mean radius exactly (the same bits whatever the split of the bed between ranks).
  ExactSum radii[1];
  std::uint64_t count[1] = {particles.size()};
  for (double r : particles.radius) radii[0].add(r);
  if (reduce) reduce->sum(radii, count);
  const double mean_radius = radii[0].value() / static_cast<double>(std::max<std::uint64_t>(1, count[0]));
  settings.skin_m = config.time.skin_fraction * mean_radius;
  settings.time_block_steps = config.parallel.time_blocks;
  if (reduce) {
    // The check the construction makes on its part of the bed, on the whole bed's largest pebble,
    // so that every rank fails together or none does.
    double max_radius = 0;
    for (double r : particles.radius) max_radius = std::max(max_radius, r);
    dem::check_periodic_lengths(box.domain, 2.0 * reduce->max(max_radius) + settings.skin_m);
  }
  std::string description = config.time.timestep_s > 0 ? fmt::format("time step {:.3g} s (set by the user)", settings.timestep_s)
                                                       : estimate.describe();
  return {dem::Simulation(std::move(particles), box.domain, box.walls, settings), box.frame, description};
}

namespace {

constexpr std::uint64_t kCrushCheckEvery = 50;

double platen_stress(const dem::Simulation& sim, const analysis::OedometerFrame& frame) {
  return scenario::platen_stress(sim.wall_loads(), frame);
}

}  // namespace

CompressionRun::CompressionRun(CompressionSetup& setup, const RunConfig& config, CompressionObserver& observer,
                               ProgressReporter& progress)
    : sim_(setup.simulation), frame_(setup.frame), config_(config), observer_(observer), progress_(progress) {
  const LoadConfig& load = config.load;
  CompressionState& st = state_;
  const auto& p = sim_.particles();
  st.start_steps = sim_.step_count();
  // Over the whole bed, exactly: a split run's ranks each hold their part (a distributed start).
  ExactSum sums[2];
  std::uint64_t count[1] = {p.size()};
  for (std::size_t i = 0; i < p.size(); ++i) sums[0].add(2.0 * p.radius[i]), sums[1].add(p.density[i]);
  if (auto* exchange = sim_.exchange()) exchange->sum(sums, count);
  const double n = static_cast<double>(std::max<std::uint64_t>(1, count[0]));
  st.initial_pebbles = count[0];
  st.mean_diameter_m = sums[0].value() / n;
  st.mean_density_kg_m3 = sums[1].value() / n;
  const dem::PlaneWall* platen = frame_.platen >= 0 ? &sim_.walls()[frame_.platen] : nullptr;
  st.bottom_m = frame_.bottom >= 0 ? sim_.walls()[frame_.bottom].offset : 0.0;
  st.height_at_contact_m = platen ? platen_z(*platen) - st.bottom_m : 0.0;
  st.result.bed_height_at_contact_m = st.height_at_contact_m;

  // Sampling interval: about stress_rows rows over a cycle of ~4 % strain (or over the duration).
  const double dt = sim_.settings().timestep_s;
  const double speed = load.platen_velocity_m_s, h_contact = st.height_at_contact_m;
  const double expected_time = load.mode == LoadMode::none    ? load.duration_s
                               : load.mode == LoadMode::servo ? load.hold_time_s + 0.03 * h_contact / speed
                                                              : 0.04 * h_contact / speed;
  const double expected_steps = expected_time / dt;
  st.sample_every = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(4.0 * expected_steps / static_cast<double>(std::max<std::size_t>(1, config.output.stress_rows))));
  st.snapshot_every = config.output.vtu_snapshots > 0
                          ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(expected_steps / static_cast<double>(config.output.vtu_snapshots)))
                          : 0;
  st.max_steps = load.mode == LoadMode::none ? static_cast<std::uint64_t>(std::ceil(load.duration_s / dt)) : UINT64_MAX;
  st.phase = load.mode == LoadMode::none ? "running" : "loading";
  if (platen && load.mode == LoadMode::cycle) sim_.walls()[frame_.platen].velocity = speed;
  st.last_row_z_m = platen ? platen_z(*platen) : 0.0;
  st.initial_energy_J = available_energy(sim_);
  st.base_timestep_s = dt;
  st.result.min_timestep_s = st.result.max_timestep_s = dt;
  constants();

  // The state at the start: a packing that already breaks a guard (pebbles placed overlapping or
  // through a wall) is refused before the first step.
  check_guards();
  st.snapshot_times_s.push_back(sim_.time());
  observer_.on_snapshot(sim_, st.result.snapshots++);
  emit(make_sample());
}

CompressionRun::CompressionRun(CompressionSetup& setup, const RunConfig& config, CompressionObserver& observer,
                               ProgressReporter& progress, CompressionState state)
    : sim_(setup.simulation), frame_(setup.frame), config_(config), observer_(observer), progress_(progress), state_(std::move(state)) {
  constants();
  progress_.resumed();
}

void CompressionRun::constants() {
  start_wall_ = omp_get_wtime();
  const LoadConfig& load = config_.load;
  const double speed = load.platen_velocity_m_s;
  servo_gain_ = load.servo_gain_m_s_Pa > 0 ? load.servo_gain_m_s_Pa : speed / (0.1 * load.servo_stress_Pa);
  max_travel_ = 0.5 * state_.height_at_contact_m;
  const double rows = static_cast<double>(std::max<std::size_t>(1, config_.output.stress_rows));
  stress_quantum_ = 2.0 * std::max(load.max_stress_Pa, load.servo_stress_Pa) / rows;
  travel_quantum_ = 0.02 * state_.height_at_contact_m / rows;
  limits_.max_overlap_fraction = config_.time.max_overlap_fraction;
  // Exempt: within a factor 2 of a softened pebble's compliance (only crushed pebbles are that soft).
  if (config_.strength.during_loading == CrushResponse::soften) {
    const double nu = config_.material.poisson_ratio;
    limits_.exempt_above_compliance_1_Pa = (1.0 - nu * nu) / (2.0 * config_.strength.softened_modulus_Pa);
  }
  limits_.platen_speed_m_s = frame_.platen >= 0 && load.mode != LoadMode::none ? speed : 0.0;
}

// Crushing during loading (beyond the paper): every kCrushCheckEvery steps, pebbles whose contact
// force passes their critical force (Eq. 7 with their own W) are removed or softened.
void CompressionRun::handle_crushing() {
  const StrengthConfig& strength = config_.strength;
  const auto convention = strength.lab_energy_per_contact == "half" ? physics::LabEnergyPerContact::half
                                                                    : physics::LabEnergyPerContact::total;
  auto& store = sim_.particles();
  dem::SubdomainExchange* exchange = sim_.exchange();  // a split run: every rank comes here at once
  auto& crushed_by_id = state_.crushed_by_id;
  if (crushed_by_id.empty()) {
    std::size_t max_id = 0;
    for (std::size_t i = 0; i < store.size(); ++i) max_id = std::max<std::size_t>(max_id, store.id[i]);
    if (exchange) max_id = static_cast<std::size_t>(exchange->max(static_cast<double>(max_id)));
    crushed_by_id.assign(max_id + 1, 0);
  }
  // Each rank judges the pebbles it owns, from all their contacts (a pebble crushes when one of its
  // contacts passes its critical force: no sum, so the same verdict whichever rank holds it).
  std::vector<double> W(crushed_by_id.size(), 0.0);
  for (std::size_t i = 0; i < store.size(); ++i)
    if (!crushed_by_id[store.id[i]]) W[store.id[i]] = store.crush_energy[i];
  const auto crushed = analysis::crushed_pebbles(analysis::contacts_of_owned_pebbles(sim_), W, convention);
  std::vector<std::size_t> mine;  // store entries newly crushed here
  for (std::size_t i = 0; i < store.size(); ++i)
    if (crushed[store.id[i]] && !crushed_by_id[store.id[i]]) mine.push_back(i);
  const std::uint64_t total = exchange ? exchange->sum(static_cast<std::uint64_t>(mine.size())) : mine.size();
  if (total == 0) return;
  // Every rank learns every crushed id, so that the run's state (which pebbles crushed, how many)
  // is the same on all of them and a checkpoint holds it whole.
  if (exchange) {
    std::vector<std::uint64_t> flags(crushed_by_id.size(), 0);
    for (std::size_t i : mine) flags[store.id[i]] = 1;
    exchange->sum({}, flags);
    for (std::size_t id = 0; id < flags.size(); ++id)
      if (flags[id]) crushed_by_id[id] = 1;
  } else {
    for (std::size_t i : mine) crushed_by_id[store.id[i]] = 1;
  }
  state_.crushed_count += total;
  complete_good_state();  // from the constants as they were, before the crushed pebbles change or go
  std::vector<bool> remove(store.size(), false);
  for (std::size_t i : mine) {
    if (strength.during_loading == CrushResponse::remove) {
      remove[i] = true;
    } else {
      store.youngs_modulus[i] = strength.softened_modulus_Pa;
      store.crush_energy[i] = 0.0;  // a softened pebble does not crush twice
      store.refresh_derived(i);
    }
  }
  // Every rank rebuilds (the pebbles' halo copies carry the new moduli, the lists lose the removed).
  if (strength.during_loading == CrushResponse::remove) sim_.remove_particles(remove);
  else sim_.invalidate_neighbors();
}

CompressionSample CompressionRun::make_sample() const {
  const CompressionState& st = state_;
  CompressionSample s;
  s.bed = analysis::sample_bed(sim_, frame_);
  s.phase = st.phase;
  const double h = s.bed.platen_position_m - st.bottom_m;
  s.strain_from_contact = st.height_at_contact_m > 0 ? (st.height_at_contact_m - h) / st.height_at_contact_m : 0.0;
  s.strain = st.height_at_seating_m > 0 ? (st.height_at_seating_m - h) / st.height_at_seating_m : 0.0;
  const double p = s.bed.platen_stress_Pa;
  const double v = frame_.platen >= 0 ? std::fabs(sim_.walls()[frame_.platen].velocity) : 0.0;
  s.inertial_number = p > 0 && h > 0 ? (v / h) * st.mean_diameter_m * std::sqrt(st.mean_density_kg_m3 / p) : 0.0;
  s.crushed_fraction = st.initial_pebbles ? static_cast<double>(st.crushed_count) / static_cast<double>(st.initial_pebbles) : 0.0;
  return s;
}

void CompressionRun::emit(CompressionSample s) {
  CompressionState& st = state_;
  st.last_row_stress_Pa = s.bed.platen_stress_Pa;
  st.last_row_z_m = s.bed.platen_position_m;
  if (config_.load.mode != LoadMode::none && st.height_at_seating_m <= 0) {
    st.before_seating.push_back(std::move(s));
    return;
  }
  if (s.phase == "loading" && s.bed.platen_stress_Pa >= config_.load.seating_stress_Pa)
    st.result.max_inertial_number = std::max(st.result.max_inertial_number, s.inertial_number);
  ++st.result.samples;
  observer_.on_sample(s);
}

void CompressionRun::check_guards() {
  const std::string problem = check_numerics(sim_, limits_, state_.initial_energy_J + state_.wall_work_J);
  if (problem.empty()) {
    last_passed_guard_ = state_.iteration;
    if (keep_good_state_ && (!have_good_ || state_.iteration % good_state_every == 0)) keep_good_state_now();
    return;
  }
  guard_failed_ = true;
  if (have_good_ && on_guard_failure) {
    complete_good_state();
    on_guard_failure(good_sim_, good_run_);
  }
  throw SimulationError(problem);
}

void CompressionRun::keep_good_states() {
  keep_good_state_ = true;
  // Called right after the construction, whose check passed at this very state: it is the first.
  if (!have_good_ && last_passed_guard_ == state_.iteration) keep_good_state_now();
}

// A copy into reused buffers, without the lists (about 400 B a pebble against 610 for the whole
// state), every good_state_every steps: under 1 % of the steps' time.
void CompressionRun::keep_good_state_now() {
  sim_.save_list_free_state(good_sim_, sim_.exchange() ? dem::ParticleStore::OwnedArrays::all : dem::ParticleStore::OwnedArrays::motion);
  good_run_ = state_;
  have_good_ = true;
}

void CompressionRun::complete_good_state() {
  if (have_good_ && !good_sim_.particles.has_constants()) good_sim_.particles.complete_constants(sim_.particles());
}

bool CompressionRun::network_check_due(std::uint64_t k) const {
  return config_.time.stability_check_steps > 0 && config_.load.mode != LoadMode::none && k % config_.time.stability_check_steps == 0;
}

bool CompressionRun::crush_check_due(std::uint64_t k) const {
  return config_.strength.during_loading != CrushResponse::none && state_.phase == "loading" && k % kCrushCheckEvery == 0;
}

bool CompressionRun::reads_pebbles_after(std::uint64_t k) const {
  const CompressionState& st = state_;
  const bool snapshot = st.snapshot_every && k % st.snapshot_every == 0;
  // (The network check also changes the time step, which a look-ahead step must not see.)
  return st.events_due != 0 || network_check_due(k) || crush_check_due(k) || snapshot || k % guard_every == 0 ||
         k % st.sample_every == 0 || k >= st.max_steps;
}

void CompressionRun::step(dem::Simulation::StepEnd next) {
  if (state_.finished) return;
  CompressionState& st = state_;
  const std::uint64_t k = ++st.iteration;
  sim_.step(reads_pebbles_after(k) ? dem::Simulation::StepEnd::settled : next);
  after_step(k);
}

void CompressionRun::account_step(const std::vector<dem::WallLoad>& loads, const std::vector<dem::PlaneWall>& walls) {
  CompressionState& st = state_;
  // The whole bed's pebbles this step, not this rank's part of a split run: those at the start
  // (summed over the ranks) less the crushed ones removed (every rank knows their count).
  const bool removing = config_.strength.during_loading == CrushResponse::remove;
  particle_steps_ += static_cast<double>(st.initial_pebbles - (removing ? st.crushed_count : 0));
  for (std::size_t w = 0; w < walls.size() && w < loads.size(); ++w)
    st.wall_work_J += std::fabs(loads[w].normal * walls[w].velocity) * sim_.settings().timestep_s;
}

void CompressionRun::after_step(std::uint64_t k) {
  CompressionState& st = state_;
  const LoadConfig& load = config_.load;
  account_step(sim_.wall_loads(), sim_.walls());
  // The last block's undo is dead once its block was kept, and the next block sizes its own: at
  // the steps whose work allocates the most (the network check's buffers, the peak's contact
  // records, a snapshot's copy) it goes, rather than sit under them (some 150 B a pebble;
  // docs/performance.md, "A run's memory, session 26"). The next block's page faults cost less
  // than a millisecond a megabyte, at most once a thousand steps.
  if (network_check_due(k) || (st.events_due & kPeakDue) || (st.snapshot_every && k % st.snapshot_every == 0))
    sim_.release_step_scratch();  // block_undo_, and the kernel's copy, which the next step fills afresh
  // The network check before the crushing: it reads the contacts of the forces just evaluated,
  // which a crush step empties (removed pebbles) or outdates (softened ones, whose halo copies on
  // other ranks keep the old modulus until the rebuild that crushing asks for: a check after it
  // saw a pair across a sub-domain face with two moduli, and a split run's step left the serial
  // one's in the 6th digit).
  if (network_check_due(k)) check_network_stability();
  if (crush_check_due(k)) handle_crushing();
  // (A failure after a look-ahead step finds the pebbles half a step on: non-finite all the same.)
  if (k % guard_every == 0 || !forces_and_velocities_finite(sim_)) check_guards();

  dem::PlaneWall* platen = frame_.platen >= 0 ? &sim_.walls()[frame_.platen] : nullptr;
  const double stress = platen ? platen_stress(sim_, frame_) : 0.0;
  // What the stress called for at the end of the last step (this one is settled for it).
  const std::uint8_t due = st.events_due;
  st.events_due = 0;
  bool sample_now = k % st.sample_every == 0 || (due & kRowDue);
  if (platen && load.mode != LoadMode::none) {
    const double h = platen_z(*platen) - st.bottom_m;
    const StressCalls calls = stress_calls(stress, platen_z(*platen), sim_.wall_loads()[frame_.platen].contacts);
    if (calls.seating) {
      const SeatingStep& seating = calls.seating_step;
      st.seating_candidate_m = seating.candidate_m;
      if (seating.fixed) {
        // The strain origin fixed. Flush the rows before it with their strain now known.
        const double h0 = seating.candidate_m;
        st.height_at_seating_m = h0;
        st.result.bed_height_at_seating_m = h0;
        for (auto& s : st.before_seating) {
          const double hs = s.bed.platen_position_m - st.bottom_m;
          s.strain = (h0 - hs) / h0;
          // As emit() counts the rows after seating: those from the crossing on (a transient
          // before it is not the loading branch above seating).
          if (s.phase == "loading" && hs <= h0 && s.bed.platen_stress_Pa >= load.seating_stress_Pa)
            st.result.max_inertial_number = std::max(st.result.max_inertial_number, s.inertial_number);
          ++st.result.samples;
          observer_.on_sample(s);
        }
        st.before_seating.clear();
      }
    }
    if (calls.over_travel)
      throw SimulationError(fmt::format("the platen travelled {:.3g} m (half the bed) without reaching {:.3g} Pa; "
                                        "the bed is too soft or the target too high",
                                        st.height_at_contact_m - h, load.max_stress_Pa));
    if (load.mode == LoadMode::cycle) {
      if (calls.residual) {
        st.result.residual_strain = (st.height_at_seating_m - h) / st.height_at_seating_m;
        st.result.residual_recorded = true;
      }
      if (due & kPeakDue) {
        CompressionSample peak = make_sample();
        auto& r = st.result;
        r.reached_peak = true;
        r.peak = peak;
        r.peak_stress_Pa = peak.bed.platen_stress_Pa;
        r.strain_at_peak = peak.strain;
        r.strain_at_peak_from_contact = peak.strain_from_contact;
        r.max_contact_force_N = peak.bed.max_contact_force_N;
        check_guards();  // a peak reached within guard_every steps must pass the guards too
        observer_.on_peak(sim_, peak);
        st.snapshot_times_s.push_back(sim_.time());
        observer_.on_snapshot(sim_, r.snapshots++);
        emit(peak);
        sample_now = false;
        st.phase = "unloading";
        platen->velocity = -load.platen_velocity_m_s;
      } else if (due & kUnloadedDue) {
        const CompressionSample last = make_sample();
        st.result.strain_at_unloaded = last.strain;
        if (!st.result.residual_recorded) st.result.residual_strain = last.strain, st.result.residual_recorded = true;
        st.result.unloaded = true;
        emit(last);
        sample_now = false;
        st.finished = true;
      } else if (calls.peak) {
        st.events_due |= kPeakDue;
      } else if (calls.unloaded) {
        st.events_due |= kUnloadedDue;
      }
    } else if (load.mode == LoadMode::servo) {
      platen->velocity = std::clamp(servo_gain_ * (load.servo_stress_Pa - stress), -load.platen_velocity_m_s, load.platen_velocity_m_s);
      if (st.hold_started_s < 0 && stress >= 0.99 * load.servo_stress_Pa) st.hold_started_s = sim_.time(), st.phase = "holding";
      if (due & kHoldEndDue) {
        emit(make_sample());
        sample_now = false;
        st.finished = true;
      } else if (st.hold_started_s >= 0 && sim_.time() - st.hold_started_s >= load.hold_time_s) {
        st.events_due |= kHoldEndDue;
      }
    }
  }
  if (sample_now) emit(make_sample());
  // The next row's call, against the row just written if there was one.
  if (platen && load.mode != LoadMode::none && !st.finished && row_called(stress, platen_z(*platen))) st.events_due |= kRowDue;
  if (st.snapshot_every && k % st.snapshot_every == 0) {
    st.snapshot_times_s.push_back(sim_.time());
    observer_.on_snapshot(sim_, st.result.snapshots++);
  }
  if (k % 500 == 0) report_progress(stress);
  if (k >= st.max_steps) st.finished = true;
}

// The a-priori step is chosen for one impact; a loaded pebble has many stiff, heavily damped
// contacts at once and needs a smaller one (dem/network_stability.h). Between checks the load
// changes by a fraction of a percent, which the safety factor covers.
void CompressionRun::check_network_stability() {
  CompressionState& st = state_;
  const auto est = dem::estimate_network_stability(sim_.particles(), sim_.pair_contacts(), sim_.wall_contacts(), sim_.walls(),
                                                   sim_.settings().forces, 25, sim_.exchange(), &stability_workspace_);
  if (!std::isfinite(est.critical_timestep_s)) return;
  auto& r = st.result;
  r.min_critical_timestep_s = r.min_critical_timestep_s > 0 ? std::min(r.min_critical_timestep_s, est.critical_timestep_s)
                                                            : est.critical_timestep_s;
  double& dt = sim_.settings().timestep_s;
  if (config_.time.timestep_s > 0) {  // the user's step is kept, but not silently
    if (dt > est.critical_timestep_s && !warned_unstable_) {
      progress_.warn(fmt::format("warning: step {}: the time step {:.3g} s set by [time] timestep is above the critical step "
                                    "{:.3g} s of the loaded contact network; expect a blow-up of the rotations (set timestep = 0 "
                                    "to let pebbledem adapt it)",
                                    sim_.step_count(), dt, est.critical_timestep_s));
      warned_unstable_ = true;
    }
    return;
  }
  const double wanted = std::min(st.base_timestep_s, config_.time.stability_safety_factor * est.critical_timestep_s);
  if (wanted == dt) return;
  dt = wanted;
  ++r.timestep_changes;
  r.min_timestep_s = std::min(r.min_timestep_s, dt);
  r.max_timestep_s = std::max(r.max_timestep_s, dt);
}

void CompressionRun::report_progress(double stress) { progress_.update(progress_state(stress)); }

ProgressState CompressionRun::progress_state(double stress) const {
  const CompressionState& st = state_;
  const LoadConfig& load = config_.load;
  const dem::PlaneWall* platen = frame_.platen >= 0 ? &sim_.walls()[frame_.platen] : nullptr;
  ProgressState state;
  // The share of the platen's travel, which the steps follow at a constant platen speed: a bed's
  // stress grows about as strain^(3/2) (Hertzian contacts), so strain as stress^(2/3).
  const double frac = load.max_stress_Pa > 0 ? std::pow(std::clamp(stress / load.max_stress_Pa, 0.0, 1.0), 2.0 / 3.0) : 0.0;
  state.fraction = load.mode == LoadMode::none ? static_cast<double>(st.iteration) / static_cast<double>(st.max_steps)
                   : st.phase == "loading"     ? 0.5 * frac
                   : st.phase == "unloading"   ? 0.5 + 0.5 * (1.0 - frac)
                   : load.mode == LoadMode::servo && st.hold_started_s >= 0
                       ? std::min(1.0, (sim_.time() - st.hold_started_s) / load.hold_time_s)
                       : 0.0;
  state.simulated_time_s = sim_.time();
  state.stress_Pa = stress;
  state.strain = st.height_at_seating_m > 0 && platen
                     ? (st.height_at_seating_m - (platen_z(*platen) - st.bottom_m)) / st.height_at_seating_m
                     : 0.0;
  state.particle_steps = particle_steps_;
  state.phase = st.phase;
  return state;
}

CompressionResult CompressionRun::finish() {
  CompressionState& st = state_;
  sim_.release_step_scratch();  // block_undo_ and the kernel's copy (after_step) before the last snapshot and the outputs
  check_guards();
  if (config_.load.mode == LoadMode::none) emit(make_sample());
  for (auto& s : st.before_seating) observer_.on_sample(s), ++st.result.samples;  // seating never reached
  st.before_seating.clear();
  st.snapshot_times_s.push_back(sim_.time());
  observer_.on_snapshot(sim_, st.result.snapshots++);
  CompressionResult result = st.result;
  result.crushed_pebbles = st.crushed_count;
  result.steps = sim_.step_count() - st.start_steps;
  result.simulated_time_s = sim_.time();
  result.wall_time_s = st.wall_time_s + (omp_get_wtime() - start_wall_);
  result.particle_steps_per_s = result.wall_time_s > 0 ? static_cast<double>(result.steps) *
                                                             static_cast<double>(st.initial_pebbles) / result.wall_time_s
                                                       : 0.0;
  return result;
}

CompressionResult run_compression(CompressionSetup& setup, const RunConfig& config, CompressionObserver& observer,
                                  ProgressReporter& progress) {
  CompressionRun run(setup, config, observer, progress);
  while (!run.finished()) run.advance(UINT64_MAX, dem::Simulation::StepEnd::next_drifted);  // nothing here reads between steps
  return run.finish();
}

}  // namespace pebbledem::scenario
