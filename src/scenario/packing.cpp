#include "scenario/packing.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <fmt/format.h>

#include "analysis/bed_sample.h"
#include "common/error.h"
#include "dem/simulation.h"
#include "dem/timestep.h"
#include "physics/damping.h"
#include "scenario/bed_geometry.h"

namespace pebbledem::scenario {
namespace {

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

}  // namespace

void insert_without_overlap(dem::ParticleStore& particles, const std::vector<double>& radii, const double lo[3],
                            const double hi[3], bool periodic_x, bool periodic_y, stats::RandomStream& random) {
  const double r_max = *std::max_element(radii.begin(), radii.end());
  const double cell = 2.0 * r_max;
  int cells[3];
  for (int a = 0; a < 3; ++a) cells[a] = std::max(1, static_cast<int>((hi[a] - lo[a]) / cell));
  const double size[3] = {(hi[0] - lo[0]) / cells[0], (hi[1] - lo[1]) / cells[1], (hi[2] - lo[2]) / cells[2]};
  std::unordered_map<long long, std::vector<std::uint32_t>> grid;
  const auto key = [&](int cx, int cy, int cz) { return (static_cast<long long>(cz) * cells[1] + cy) * cells[0] + cx; };
  const double period[2] = {hi[0] - lo[0], hi[1] - lo[1]};
  const std::size_t first = particles.size();
  for (std::size_t n = 0; n < radii.size(); ++n) {
    const double r = radii[n];
    bool placed = false;
    for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
      const double px = periodic_x ? random.uniform(lo[0], hi[0]) : random.uniform(lo[0] + r, hi[0] - r);
      const double py = periodic_y ? random.uniform(lo[1], hi[1]) : random.uniform(lo[1] + r, hi[1] - r);
      const double pz = random.uniform(lo[2] + r, hi[2] - r);
      const int cx = std::min(cells[0] - 1, static_cast<int>((px - lo[0]) / size[0]));
      const int cy = std::min(cells[1] - 1, static_cast<int>((py - lo[1]) / size[1]));
      const int cz = std::min(cells[2] - 1, static_cast<int>((pz - lo[2]) / size[2]));
      bool overlaps = false;
      for (int dz = -1; dz <= 1 && !overlaps; ++dz)
        for (int dy = -1; dy <= 1 && !overlaps; ++dy)
          for (int dx = -1; dx <= 1 && !overlaps; ++dx) {
            int x = cx + dx, y = cy + dy, z = cz + dz;
            if (z < 0 || z >= cells[2]) continue;
            if (periodic_x) x = (x + cells[0]) % cells[0];
            else if (x < 0 || x >= cells[0]) continue;
            if (periodic_y) y = (y + cells[1]) % cells[1];
            else if (y < 0 || y >= cells[1]) continue;
            auto it = grid.find(key(x, y, z));
            if (it == grid.end()) continue;
            for (auto q : it->second) {
              double ddx = px - particles.x[q], ddy = py - particles.y[q];
              const double ddz = pz - particles.z[q];
              if (periodic_x) ddx -= period[0] * std::round(ddx / period[0]);
              if (periodic_y) ddy -= period[1] * std::round(ddy / period[1]);
              const double reach = r + particles.radius[q];
              if (ddx * ddx + ddy * ddy + ddz * ddz < reach * reach) {
                overlaps = true;
                break;
              }
            }
          }
      if (overlaps) continue;
      const std::size_t index = particles.add({px, py, pz}, r, 1.0, 1.0, 0.0);
      grid[key(cx, cy, cz)].push_back(static_cast<std::uint32_t>(index));
      placed = true;
    }
    if (!placed)
      throw SimulationError(fmt::format("random insertion placed only {} of {} pebbles: the insertion volume is too "
                                        "dense (raise [pack] insertion_expansion)",
                                        particles.size() - first, radii.size()));
  }
}

void measure_packing(const dem::ParticleStore& s, double area_m2, double& height, double& total, double& bulk) {
  height = 0;
  double volume = 0, mean_d = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    height = std::max(height, s.z[i] + s.radius[i]);
    volume += sphere_volume(s.radius[i]);
    mean_d += 2.0 * s.radius[i];
  }
  mean_d /= static_cast<double>(std::max<std::size_t>(1, s.size()));
  total = volume / (area_m2 * height);
  // Bulk: pebble volume with centres in the slab, over the slab volume (the slab is far enough
  // from the bottom wall and the rough top that the pebbles cut by its faces balance out).
  const double z_lo = 2.0 * mean_d, z_hi = height - 2.0 * mean_d;
  double slab = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.z[i] >= z_lo && s.z[i] < z_hi) slab += sphere_volume(s.radius[i]);
  bulk = z_hi > z_lo ? slab / (area_m2 * (z_hi - z_lo)) : total;
}

namespace {

// The inserted bed as a Simulation at the start of the packing: random insertion without overlap,
// per-pebble E and W from their seeded streams, the first phase's settings (compaction:
// frictionless, no gravity, lid on; pouring: friction and gravity from the start).
dem::Simulation make_inserted_bed(const RunConfig& config, const std::vector<double>& radii, const ModulusAssignment& moduli,
                                  const BedBox& box, double insert_height, double expansion, PackResult& result) {
  const auto& bed = config.bed;
  const std::size_t n = radii.size();
  stats::RandomStream position_stream(config.pack.seed, 2), strength_stream(config.pack.seed, 4);
  const stats::Weibull strength = strength_distribution(config.strength, config.material.preset);
  const bool compaction = config.pack.method == PackMethod::compaction;
  dem::ParticleStore particles;
  particles.reserve(n);
  const double lo[3] = {-bed.half_width_x_m, -expansion * bed.half_width_y_m, 0.0};
  const double hi[3] = {bed.half_width_x_m, expansion * bed.half_width_y_m, insert_height};
  insert_without_overlap(particles, radii, lo, hi, bed.periodic_x, true, position_stream);
  for (std::size_t i = 0; i < n; ++i) {
    particles.density[i] = config.material.density_kg_m3;
    particles.youngs_modulus[i] = moduli.E_Pa[i];
    particles.poisson_ratio[i] = config.material.poisson_ratio;
    particles.crush_energy[i] = strength.sample(strength_stream);
    particles.refresh_derived(i);
  }

  dem::SimulationSettings settings;
  settings.forces.damping_factor = physics::damping_factor(config.contact.restitution);
  settings.forces.limit_force = config.contact.limit_force;
  settings.forces.rolling_friction = config.contact.rolling_friction;
  settings.forces.local_damping = config.pack.local_damping;
  const auto estimate = dem::estimate_timestep(particles, box.walls, config.time.safety_factor, 1.0);
  settings.timestep_s = config.time.timestep_s > 0 ? config.time.timestep_s : estimate.chosen_s;
  result.timestep_description = config.time.timestep_s > 0 ? fmt::format("time step {:.3g} s (set by the user)", settings.timestep_s)
                                                           : estimate.describe();
  double mean_radius = 0;
  for (double r : radii) mean_radius += r;
  mean_radius /= static_cast<double>(n);
  settings.skin_m = config.time.skin_fraction * mean_radius;

  auto walls = box.walls;
  if (compaction) {
    settings.forces.friction = 0.0;
    settings.forces.gravity_z = 0.0;
    for (auto& w : walls) w.friction = 0.0;
  } else {
    settings.forces.friction = config.contact.friction;
    settings.forces.gravity_z = -config.time.gravity_m_s2;
  }
  return dem::Simulation(std::move(particles), box.domain, walls, settings);
}

}  // namespace

PackResult pack_bed(const RunConfig& config, ProgressReporter& progress, const PackSplit* split, PackControl* control) {
  const double start_wall = omp_get_wtime();
  const auto& bed = config.bed;
  const std::size_t n = bed.n_pebbles;
  // Radii and moduli come from their seeded streams whether the packing starts or resumes: the lid
  // height and the result's modulus classes need them, and they cost n draws.
  stats::RandomStream radius_stream(config.pack.seed, 1), modulus_stream(config.pack.seed, 3);
  const std::vector<double> radii = draw_radii(bed, n, radius_stream);
  PackResult result;
  result.moduli = assign_moduli(config, n, modulus_stream);

  double pebble_volume = 0;
  for (double r : radii) pebble_volume += sphere_volume(r);
  const double area = (2.0 * bed.half_width_x_m) * (2.0 * bed.half_width_y_m);
  const bool compaction = config.pack.method == PackMethod::compaction;
  const double lid = pebble_volume / (config.pack.target_packing_fraction * area);
  const double expansion = compaction ? config.pack.insertion_expansion : 1.0;
  // Pouring inserts into a column about 2.2 times the final height (insertion fraction ~0.29).
  const double insert_height = compaction ? lid : lid * 2.2;
  result.lid_height_m = compaction ? lid : 0.0;
  BedBox box = make_bed_box(config, insert_height, expansion * bed.half_width_y_m, compaction);

  const bool resuming = control && control->resume_state;
  PackingProgress state;
  if (resuming) state = control->resume, progress.resumed();
  else state.phase = compaction ? PackingProgress::compaction : PackingProgress::settling;
  dem::Simulation sim = resuming ? dem::Simulation(std::move(*control->resume_state))
                                 : make_inserted_bed(config, radii, result.moduli, box, insert_height, expansion, result);
  if (resuming) result.timestep_description = state.timestep_description;
  else state.timestep_description = result.timestep_description, state.y_start_m = sim.domain().length(1);
  std::unique_ptr<dem::SubdomainExchange> exchange;
  if (split) {
    // Every rank holds the whole bed here (inserted, or the gathered checkpoint): the split keeps
    // each rank's part.
    exchange = split->make_exchange(sim);
    sim.redistribute(exchange.get(), true);
  }
  if (!resuming && !compaction) sim.walls()[box.frame.platen].active = false;  // pouring: no lid
  const double dt = sim.settings().timestep_s;
  result.timestep_s = dt;
  const double ke_threshold = config.pack.kinetic_energy_per_pebble_J * static_cast<double>(n);
  const auto compaction_steps = static_cast<std::uint64_t>(std::ceil(config.pack.compaction_time_s / dt));
  const auto max_relax_steps = static_cast<std::uint64_t>(std::ceil(config.pack.max_relaxation_time_s / dt));
  const double y_start = state.y_start_m, y_end = 2.0 * bed.half_width_y_m;
  // The compaction's length is known, the relaxations' are not (they end when the bed is at rest):
  // the compaction reports its own fraction and ETA, the relaxations an open end and the kinetic
  // energy they wait to fall below.
  const auto report = [&](const std::string& phase, double fraction, bool end_known) {
    ProgressState p;
    p.fraction = fraction;
    p.end_known = end_known;
    p.simulated_time_s = sim.time();
    p.particle_steps = static_cast<double>(sim.step_count()) * static_cast<double>(n);
    p.phase = phase;
    progress.update(p);
  };
  // After each step: the caller may checkpoint, and may stop the packing there.
  const auto stop_here = [&]() {
    if (!control || !control->after_step) return false;
    state.wall_time_s_before = control->resume.wall_time_s_before + (omp_get_wtime() - start_wall);
    return control->after_step(sim, state);
  };
  // How a relaxation step ends: settled where the packing reads the pebbles after it (`reads`:
  // the kinetic energy, the end of a phase) or the caller may checkpoint; else with the look-ahead.
  const auto step_end = [&](bool reads) {
    const bool caller_acts = control && control->after_step &&
                             (!control->may_act_after || control->may_act_after(sim.step_count() + 1));
    return reads || caller_acts ? dem::Simulation::StepEnd::settled : dem::Simulation::StepEnd::next_drifted;
  };
  const auto stopped = [&]() {
    result.stopped = true;
    result.steps = sim.step_count();
    return std::move(result);
  };

  // The lid is a pressure-limited piston: it stays at the target height unless the bed jams
  // first (its stress above jamming_stress), then it backs off, so that the compaction never
  // stores more elastic energy than that stress allows; the bed then reaches the densest
  // frictionless packing it can, reported as the packing fraction.
  dem::PlaneWall& lid_wall = sim.walls()[box.frame.platen];
  const double lid_speed = config.pack.lid_speed_m_s;  // well below the pebbles' elastic wave speeds
  const double jamming_stress = config.pack.jamming_stress_Pa;
  const auto control_lid = [&]() {
    const double stress = sim.wall_loads()[box.frame.platen].normal / box.frame.area_m2;
    if (stress > jamming_stress) lid_wall.velocity = -lid_speed * std::min(1.0, stress / jamming_stress - 1.0);
    else if (platen_z(lid_wall) > lid + 1e-12) lid_wall.velocity = lid_speed * std::min(1.0, 1.0 - stress / jamming_stress);
    else lid_wall.velocity = 0.0;
  };

  if (state.phase == PackingProgress::compaction) {
    // Frictionless, no gravity, lid on: y shrinks to its final extent.
    while (state.k < compaction_steps) {
      const std::uint64_t k = ++state.k;
      const double t = static_cast<double>(k) / static_cast<double>(compaction_steps);
      sim.rescale_periodic_axis(1, y_start + (y_end - y_start) * t, config.pack.affine_neighbor_reference);
      control_lid();
      sim.step();
      if (k % 200 == 0) report("compacting", static_cast<double>(k) / static_cast<double>(compaction_steps), true);
      if (state.k < compaction_steps && stop_here()) return stopped();
    }
    state.compaction_steps = sim.step_count();
    state.phase = PackingProgress::relaxation_under_lid, state.k = 0;
  }
  if (state.phase == PackingProgress::relaxation_under_lid) {
    // Let the frictionless bed come to rest under the lid before releasing it.
    while (state.k < max_relax_steps) {
      control_lid();  // the walls and their loads only: a look-ahead step may come before
      sim.step(step_end(state.k % 100 == 0 || state.k + 1 >= max_relax_steps));
      const std::uint64_t k = state.k++;
      if (k % 100 == 0) {
        const double ke = analysis::kinetic_energy(sim);
        if (ke < ke_threshold) break;
        if (k % 1000 == 0) report(fmt::format("relaxing under the lid KE={:.2e} J (at rest below {:.2e} J)", ke, ke_threshold), 0, false);
      }
      if (state.k < max_relax_steps && stop_here()) return stopped();
    }
    lid_wall.velocity = 0.0;
    state.lid_relaxation_steps = sim.step_count() - state.compaction_steps;
    state.lid_height_m = platen_z(lid_wall);
    // Release the lid; friction and gravity on.
    sim.walls()[box.frame.platen].active = false;
    for (auto& w : sim.walls()) w.friction = config.contact.wall_friction;
    sim.settings().forces.friction = config.contact.friction;
    sim.settings().forces.gravity_z = -config.time.gravity_m_s2;
    sim.invalidate_neighbors();
    state.phase = PackingProgress::settling, state.k = 0;
  }
  result.compaction_steps = state.compaction_steps;
  result.lid_relaxation_steps = state.lid_relaxation_steps;
  if (compaction) result.lid_height_m = state.lid_height_m;

  // Relax until the kinetic energy has died away (checked every 100 steps, after a minimum time
  // for the bed to feel gravity).
  const std::uint64_t min_steps = static_cast<std::uint64_t>(std::ceil(2e-4 / dt));
  while (state.k < max_relax_steps) {
    sim.step(step_end(state.k % 100 == 0 || state.k + 1 >= max_relax_steps));
    const std::uint64_t k = state.k++;
    if (k % 100 == 0) {
      const double ke = analysis::kinetic_energy(sim);
      if (k >= min_steps && ke < ke_threshold) {
        result.settled = true;
        break;
      }
      if (k % 1000 == 0) report(fmt::format("settling KE={:.2e} J (at rest below {:.2e} J)", ke, ke_threshold), 0, false);
    }
    if (state.k < max_relax_steps && stop_here()) return stopped();
  }
  result.final_kinetic_energy_J = analysis::kinetic_energy(sim);
  result.steps = sim.step_count();
  result.settling_steps = result.steps - result.compaction_steps - result.lid_relaxation_steps;
  result.rebuilds = sim.rebuild_count();
  result.phase_times = sim.phase_times();
  result.simulated_time_s = sim.time();
  // Hand back the pebbles in id order (stable output whatever the internal sorting and split).
  dem::ParticleStore gathered;
  if (split) gathered = split->gather(sim);
  dem::ParticleStore& final_particles = split ? gathered : sim.particles();
  final_particles.clear_ghosts();
  dem::wrap_into_box(final_particles, sim.domain());
  std::vector<std::uint32_t> order(final_particles.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[final_particles.id[i]] = static_cast<std::uint32_t>(i);
  final_particles.permute(order);
  result.particles = std::move(final_particles);
  measure_packing(result.particles, area, result.bed_height_m, result.packing_fraction_total, result.packing_fraction_bulk);
  result.wall_time_s = (control ? control->resume.wall_time_s_before : 0.0) + (omp_get_wtime() - start_wall);
  return result;
}

}  // namespace pebbledem::scenario
