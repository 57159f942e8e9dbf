#include "scenario/compression.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "common/error.h"
#include "dem/timestep.h"
#include "analysis/crush_prediction.h"
#include "physics/damping.h"
#include "scenario/bed_geometry.h"

namespace pebbledem::scenario {

CompressionSetup make_compression(const RunConfig& config, dem::ParticleStore particles) {
  double top = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) top = std::max(top, particles.z[i] + particles.radius[i]);
  BedBox box = make_bed_box(config, top, config.bed.half_width_y_m, config.load.mode != LoadMode::none);
  dem::SimulationSettings settings;
  settings.forces.friction = config.contact.friction;
  settings.forces.damping_factor = physics::damping_factor(config.contact.restitution);
  settings.forces.limit_force = config.contact.limit_force;
  settings.forces.rolling_friction = config.contact.rolling_friction;
  settings.forces.gravity_z = -config.time.gravity_m_s2;
  const auto estimate = dem::estimate_timestep(particles, box.walls, config.time.safety_factor, 1.0);
  settings.timestep_s = config.time.timestep_s > 0 ? config.time.timestep_s : estimate.chosen_s;
  double mean_radius = 0;
  for (double r : particles.radius) mean_radius += r;
  mean_radius /= static_cast<double>(std::max<std::size_t>(1, particles.size()));
  settings.skin_m = config.time.skin_fraction * mean_radius;
  std::string description = config.time.timestep_s > 0 ? fmt::format("time step {:.3g} s (set by the user)", settings.timestep_s)
                                                       : estimate.describe();
  return {dem::Simulation(std::move(particles), box.domain, box.walls, settings), box.frame, description};
}

CompressionResult run_compression(CompressionSetup& setup, const RunConfig& config, CompressionObserver& observer,
                                  ProgressReporter& progress) {
  dem::Simulation& sim = setup.simulation;
  const analysis::OedometerFrame& frame = setup.frame;
  const LoadConfig& load = config.load;
  const double start_wall = omp_get_wtime();
  const std::uint64_t start_steps = sim.step_count();
  const double dt = sim.settings().timestep_s;
  const std::size_t n = sim.particles().size();
  double mean_diameter = 0, mean_density = 0;
  for (std::size_t i = 0; i < n; ++i) mean_diameter += 2.0 * sim.particles().radius[i], mean_density += sim.particles().density[i];
  mean_diameter /= static_cast<double>(std::max<std::size_t>(1, n));
  mean_density /= static_cast<double>(std::max<std::size_t>(1, n));

  dem::PlaneWall* platen = frame.platen >= 0 ? &sim.walls()[frame.platen] : nullptr;
  const double bottom = frame.bottom >= 0 ? sim.walls()[frame.bottom].offset : 0.0;
  const double h_contact = platen ? platen_z(*platen) - bottom : 0.0;
  CompressionResult result;
  result.bed_height_at_contact_m = h_contact;

  // Sampling interval: about stress_rows rows over a cycle of ~4 % strain (or over the duration).
  const double speed = load.platen_velocity_m_s;
  double expected_time = load.mode == LoadMode::none ? load.duration_s
                         : load.mode == LoadMode::servo ? load.hold_time_s + 0.03 * h_contact / speed
                                                        : 0.04 * h_contact / speed;
  const double expected_steps = expected_time / dt;
  const auto sample_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(4.0 * expected_steps / static_cast<double>(std::max<std::size_t>(1, config.output.stress_rows))));
  const auto snapshot_every = config.output.vtu_snapshots > 0
                                  ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(expected_steps / static_cast<double>(config.output.vtu_snapshots)))
                                  : 0;

  std::string phase = load.mode == LoadMode::none ? "running" : "loading";
  if (platen && load.mode == LoadMode::cycle) platen->velocity = speed;
  double h_seating = 0;
  std::vector<CompressionSample> before_seating;
  double hold_started = -1;
  const double servo_gain = load.servo_gain_m_s_Pa > 0 ? load.servo_gain_m_s_Pa : speed / (0.1 * load.servo_stress_Pa);
  const double max_travel = 0.5 * h_contact;

  // Crushing during loading (beyond the paper): every crush_check_every steps, pebbles whose
  // contact force passes their critical force (Eq. 7 with their own W) are removed or softened.
  const StrengthConfig& strength = config.strength;
  const auto convention = strength.lab_energy_per_contact == "half" ? physics::LabEnergyPerContact::half
                                                                    : physics::LabEnergyPerContact::total;
  const std::uint64_t crush_check_every = 50;
  std::vector<bool> crushed_by_id;
  std::size_t crushed_count = 0;
  const auto handle_crushing = [&]() {
    auto& store = sim.particles();
    if (crushed_by_id.empty()) {
      std::size_t max_id = 0;
      for (auto id : store.id) max_id = std::max<std::size_t>(max_id, id);
      crushed_by_id.assign(max_id + 1, false);
    }
    std::size_t max_id = crushed_by_id.size();
    std::vector<double> W(max_id, 0.0);
    for (std::size_t i = 0; i < store.size(); ++i)
      if (!crushed_by_id[store.id[i]]) W[store.id[i]] = store.crush_energy[i];
    const auto contacts = analysis::touching_contacts(sim);
    const auto crushed = analysis::crushed_pebbles(contacts, W, convention);
    std::vector<bool> remove(store.size(), false);
    bool any = false;
    for (std::size_t i = 0; i < store.size(); ++i) {
      const auto id = store.id[i];
      if (!crushed[id] || crushed_by_id[id]) continue;
      crushed_by_id[id] = true;
      ++crushed_count;
      any = true;
      if (strength.during_loading == CrushResponse::remove) {
        remove[i] = true;
      } else {
        store.youngs_modulus[i] = strength.softened_modulus_Pa;
        store.crush_energy[i] = 0.0;  // a softened pebble does not crush twice
        store.refresh_derived(i);
      }
    }
    if (!any) return;
    if (strength.during_loading == CrushResponse::remove) sim.remove_particles(remove);
    else sim.invalidate_neighbors();
  };

  const auto make_sample = [&]() {
    CompressionSample s;
    s.bed = analysis::sample_bed(sim, frame);
    s.phase = phase;
    const double h = s.bed.platen_position_m - bottom;
    s.strain_from_contact = h_contact > 0 ? (h_contact - h) / h_contact : 0.0;
    s.strain = h_seating > 0 ? (h_seating - h) / h_seating : 0.0;
    const double p = s.bed.platen_stress_Pa;
    const double v = platen ? std::fabs(platen->velocity) : 0.0;
    s.inertial_number = p > 0 && h > 0 ? (v / h) * mean_diameter * std::sqrt(mean_density / p) : 0.0;
    s.crushed_fraction = n ? static_cast<double>(crushed_count) / static_cast<double>(n) : 0.0;
    return s;
  };
  const double rows = static_cast<double>(std::max<std::size_t>(1, config.output.stress_rows));
  const double stress_quantum = 2.0 * std::max(load.max_stress_Pa, load.servo_stress_Pa) / rows;
  const double travel_quantum = 0.02 * h_contact / rows;
  double last_row_stress = 0, last_row_z = platen ? platen_z(*platen) : 0.0;
  const auto emit = [&](CompressionSample s) {
    last_row_stress = s.bed.platen_stress_Pa;
    last_row_z = s.bed.platen_position_m;
    if (load.mode != LoadMode::none && h_seating <= 0) {
      before_seating.push_back(std::move(s));
      return;
    }
    if (s.phase == "loading" && s.bed.platen_stress_Pa >= load.seating_stress_Pa)
      result.max_inertial_number = std::max(result.max_inertial_number, s.inertial_number);
    ++result.samples;
    observer.on_sample(s);
  };
  observer.on_snapshot(sim, result.snapshots++);
  emit(make_sample());

  const std::uint64_t max_steps = load.mode == LoadMode::none ? static_cast<std::uint64_t>(std::ceil(load.duration_s / dt))
                                                              : UINT64_MAX;
  bool finished = false;
  for (std::uint64_t k = 1; !finished && k <= max_steps; ++k) {
    sim.step();
    if (strength.during_loading != CrushResponse::none && phase == "loading" && k % crush_check_every == 0) handle_crushing();
    const double stress = platen && frame.platen < static_cast<int>(sim.wall_loads().size())
                              ? sim.wall_loads()[frame.platen].normal / frame.area_m2 : 0.0;
    // Rows come at even steps of stress or of platen travel, whichever comes first, so that the
    // curve is resolved however stiff the bed turns out to be (capped by a step interval).
    bool sample_now = k % sample_every == 0;
    if (platen && load.mode != LoadMode::none) {
      const double travel = std::fabs(platen_z(*platen) - last_row_z);
      if (std::fabs(stress - last_row_stress) >= stress_quantum || travel >= travel_quantum) sample_now = true;
    }
    if (platen && load.mode != LoadMode::none) {
      const double h = platen_z(*platen) - bottom;
      if (h_seating <= 0 && stress >= load.seating_stress_Pa) {
        // Seating reached: the strain origin. Flush the rows before it with their strain now known.
        h_seating = h;
        result.bed_height_at_seating_m = h;
        for (auto& s : before_seating) {
          const double hs = s.bed.platen_position_m - bottom;
          s.strain = (h_seating - hs) / h_seating;
          ++result.samples;
          observer.on_sample(s);
        }
        before_seating.clear();
      }
      if (h_contact - h > max_travel)
        throw SimulationError(fmt::format("the platen travelled {:.3g} m (half the bed) without reaching {:.3g} Pa; "
                                          "the bed is too soft or the target too high", h_contact - h, load.max_stress_Pa));
      if (load.mode == LoadMode::cycle) {
        if (phase == "loading" && stress >= load.max_stress_Pa) {
          CompressionSample peak = make_sample();
          result.reached_peak = true;
          result.peak = peak;
          result.peak_stress_Pa = peak.bed.platen_stress_Pa;
          result.strain_at_peak = peak.strain;
          result.strain_at_peak_from_contact = peak.strain_from_contact;
          result.max_contact_force_N = peak.bed.max_contact_force_N;
          observer.on_peak(sim, peak);
          observer.on_snapshot(sim, result.snapshots++);
          emit(peak);
          sample_now = false;
          phase = "unloading";
          platen->velocity = -speed;
        } else if (phase == "unloading" && (stress <= 1e-4 * load.max_stress_Pa || sim.wall_loads()[frame.platen].contacts == 0)) {
          const CompressionSample last = make_sample();
          result.residual_strain = last.strain;
          result.unloaded = true;
          emit(last);
          sample_now = false;
          finished = true;
        }
      } else if (load.mode == LoadMode::servo) {
        platen->velocity = std::clamp(servo_gain * (load.servo_stress_Pa - stress), -speed, speed);
        if (hold_started < 0 && stress >= 0.99 * load.servo_stress_Pa) hold_started = sim.time(), phase = "holding";
        if (hold_started >= 0 && sim.time() - hold_started >= load.hold_time_s) {
          emit(make_sample());
          sample_now = false;
          finished = true;
        }
      }
    }
    if (sample_now) emit(make_sample());
    if (snapshot_every && k % snapshot_every == 0) observer.on_snapshot(sim, result.snapshots++);
    if (k % 500 == 0) {
      ProgressState state;
      const double frac = load.max_stress_Pa > 0 ? std::clamp(stress / load.max_stress_Pa, 0.0, 1.0) : 0.0;
      state.fraction = load.mode == LoadMode::none ? static_cast<double>(k) / static_cast<double>(max_steps)
                       : phase == "loading" ? 0.5 * frac
                       : phase == "unloading" ? 0.5 + 0.5 * (1.0 - frac)
                       : load.mode == LoadMode::servo && hold_started >= 0 ? std::min(1.0, (sim.time() - hold_started) / load.hold_time_s)
                                                                           : 0.0;
      state.simulated_time_s = sim.time();
      state.stress_Pa = stress;
      state.strain = h_seating > 0 ? (h_seating - (platen_z(*platen) - bottom)) / h_seating : 0.0;
      state.particle_steps = static_cast<double>(sim.step_count() - start_steps) * static_cast<double>(n);
      state.phase = phase;
      progress.update(state);
    }
  }
  if (load.mode == LoadMode::none) emit(make_sample());
  for (auto& s : before_seating) observer.on_sample(s), ++result.samples;  // seating never reached
  observer.on_snapshot(sim, result.snapshots++);
  result.crushed_pebbles = crushed_count;
  result.steps = sim.step_count() - start_steps;
  result.simulated_time_s = sim.time();
  result.wall_time_s = omp_get_wtime() - start_wall;
  result.particle_steps_per_s = result.wall_time_s > 0 ? static_cast<double>(result.steps) * static_cast<double>(n) / result.wall_time_s : 0.0;
  return result;
}

}  // namespace pebbledem::scenario
