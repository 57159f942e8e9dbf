#include "scenario/numerical_guards.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "analysis/bed_sample.h"
#include "common/exact_sum.h"
#include "dem/timestep.h"

namespace pebbledem::scenario {
namespace {

// "pebbles 3, 17, 40 and 12 more" from store indices.
std::string name_pebbles(const dem::ParticleStore& s, const std::vector<std::size_t>& indices) {
  std::string out = indices.size() == 1 ? "pebble " : "pebbles ";
  for (std::size_t k = 0; k < std::min<std::size_t>(indices.size(), 5); ++k)
    out += (k ? ", " : "") + std::to_string(s.id[indices[k]]);
  if (indices.size() > 5) out += fmt::format(" and {} more", indices.size() - 5);
  return out;
}

bool finite3(double a, double b, double c) { return std::isfinite(a) && std::isfinite(b) && std::isfinite(c); }

}  // namespace

bool forces_and_velocities_finite(const dem::Simulation& sim) {
  // Taken by the last force evaluation, where the values were in cache (a pass of its own over
  // the six arrays cost 4.5 % of a bed A.1 cycle); a split run agreed on it over all ranks at the
  // end of the step (dem/wall_load_sum.h), so every rank takes the same branch and the guards
  // that follow are collective.
  return sim.all_forces_finite();
}

double available_energy(const dem::Simulation& sim) {
  const auto& s = sim.particles();
  const double g = std::fabs(sim.settings().forces.gravity_z);
  const double floor_z = sim.domain().lo[2];
  ExactSum potential[1];
  for (std::size_t i = 0; i < s.size(); ++i) potential[0].add(s.mass[i] * g * std::max(0.0, s.z[i] - floor_z));
  if (auto* exchange = sim.exchange()) exchange->sum(potential, {});
  return analysis::kinetic_energy(sim) + potential[0].value();
}

std::string likely_cause(const dem::Simulation& sim, const GuardLimits& limits) {
  const auto& s = sim.particles();
  if (s.size() == 0) return "no pebbles";
  if (sim.step_count() == 0)
    return "it is there before the first step: the packing places pebbles overlapping or through a wall; "
           "fix the packing file or pack the bed again";
  const double dt = sim.settings().timestep_s;
  const auto critical = dem::estimate_timestep(s, sim.walls(), 1.0, 1.0);
  const double limit = std::min(critical.rayleigh_s, 0.5 * critical.hertz_s);
  if (dt > 0.5 * limit)
    return fmt::format("the time step {:.3g} s is {:.0f} % of the critical step {:.3g} s of the stiffest contact "
                       "(the default is 20 %): too large; lower [time] timestep or safety_factor",
                       dt, 100.0 * dt / limit, limit);
  // Impact overlap of the softest pebble against a wall at the platen speed (Hertz).
  std::size_t softest = 0;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (s.elastic_compliance[i] > s.elastic_compliance[softest] && s.elastic_compliance[i] < limits.exempt_above_compliance_1_Pa)
      softest = i;
  double wall_compliance = 0;
  for (const auto& w : sim.walls()) wall_compliance = std::max(wall_compliance, w.elastic_compliance());
  const double v = limits.platen_speed_m_s;
  if (v > 0) {
    const double E_star = 1.0 / (s.elastic_compliance[softest] + wall_compliance);
    const double delta = std::pow(15.0 * s.mass[softest] * v * v / (16.0 * E_star * std::sqrt(s.radius[softest])), 0.4);
    const double per_step = v * dt / s.radius[softest];
    if (delta > 0.25 * limits.max_overlap_fraction * s.radius[softest] || per_step > 0.01 * limits.max_overlap_fraction)
      return fmt::format("the platen is too fast: at {:.3g} m/s an impact overlaps the softest pebble by {:.2g} % of its "
                         "radius and the platen moves {:.2g} % of a radius per step; lower [load] platen_velocity",
                         v, 100.0 * delta / s.radius[softest], 100.0 * per_step);
  }
  return fmt::format("neither the time step ({:.0f} % of the critical {:.3g} s) nor the platen explains it: check the "
                     "packing for pebbles placed overlapping or through a wall, and the moduli (softest pebble {} at {:.3g} Pa)",
                     100.0 * dt / limit, limit, s.id[softest], s.youngs_modulus[softest]);
}

namespace {

// The checks on this rank's pebbles and contacts; `kinetic` is the whole bed's kinetic energy.
std::string local_problem(const dem::Simulation& sim, const GuardLimits& limits, double energy_in_J, double kinetic) {
  const auto& s = sim.particles();
  const std::size_t n = s.size();
  const auto fail = [&](const std::string& what) {
    return fmt::format("step {}: {}; likely cause: {}", sim.step_count(), what, likely_cause(sim, limits));
  };

  std::vector<std::size_t> bad;
  for (std::size_t i = 0; i < n; ++i)
    if (!finite3(s.x[i], s.y[i], s.z[i]) || !finite3(s.vx[i], s.vy[i], s.vz[i]) || !finite3(s.fx[i], s.fy[i], s.fz[i]) ||
        !finite3(s.wx[i], s.wy[i], s.wz[i]) || !finite3(s.tx[i], s.ty[i], s.tz[i]))
      bad.push_back(i);
  if (!bad.empty()) return fail("non-finite position, velocity or force of " + name_pebbles(s, bad));

  // A pebble far outside the box (beyond a box length plus a diameter) has been thrown out.
  double max_radius = 0;
  for (std::size_t i = 0; i < n; ++i) max_radius = std::max(max_radius, s.radius[i]);
  const auto& d = sim.domain();
  for (std::size_t i = 0; i < n; ++i) {
    const double c[3] = {s.x[i], s.y[i], s.z[i]};
    for (int a = 0; a < 3; ++a) {
      const double margin = d.length(a) + 2.0 * max_radius;
      if (c[a] < d.lo[a] - margin || c[a] > d.hi[a] + margin) {
        bad.push_back(i);
        break;
      }
    }
  }
  if (!bad.empty()) return fail(name_pebbles(s, bad) + " left the box");
  std::string through;
  for (const auto& w : sim.walls()) {
    if (!w.active) continue;
    for (std::size_t i = 0; i < n; ++i)
      if (w.distance(s.x[i], s.y[i], s.z[i]) < 0.0) bad.push_back(i);
    if (!bad.empty()) return fail(name_pebbles(s, bad) + " passed through the " + w.name + " wall");
  }

  // Overlaps: pebble pairs and wall contacts, as a fraction of the smaller radius.
  const auto exempt = [&](std::size_t e) { return s.elastic_compliance[e] >= limits.exempt_above_compliance_1_Pa; };
  double worst = 0;
  std::string worst_what;
  const auto& pairs = sim.pair_contacts();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double delta = pairs.overlap[k];
    if (delta <= 0) continue;
    // The pair's two entries, owned, periodic images or halo copies alike (all carry compliances).
    const std::size_t i = pairs.first[k], j = pairs.second[k];
    if (exempt(i) || exempt(j)) continue;
    const double fraction = delta / std::min(s.radius[i], s.radius[j]);
    if (fraction > limits.max_overlap_fraction && fraction > worst) {
      worst = fraction;
      worst_what = fmt::format("pebbles {} and {} overlap", s.pebble_id(i), s.pebble_id(j));
    }
  }
  const auto& wc = sim.wall_contacts();
  for (std::size_t k = 0; k < wc.size(); ++k) {
    const std::size_t i = wc.pebble[k];
    if (wc.overlap[k] <= 0 || exempt(i)) continue;
    const double fraction = wc.overlap[k] / s.radius[i];
    if (fraction > limits.max_overlap_fraction && fraction > worst) {
      worst = fraction;
      worst_what = fmt::format("pebble {} overlaps the {} wall", s.id[i], sim.walls()[wc.wall[k]].name);
    }
  }
  if (worst > 0)
    return fail(fmt::format("{} by {:.3g} % of the radius (limit [time] max_overlap_fraction = {:.3g} %)", worst_what,
                            100.0 * worst, 100.0 * limits.max_overlap_fraction));

  const double budget = limits.energy_factor * energy_in_J + 1e-18;
  if (!(kinetic <= budget)) {
    std::size_t fastest = 0;
    double v2max = -1;
    for (std::size_t i = 0; i < n; ++i) {
      const double v2 = s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i];
      if (v2 > v2max) v2max = v2, fastest = i;
    }
    return fail(fmt::format("kinetic energy {:.3g} J is above {:g} x the energy put in ({:.3g} J; fastest: pebble {} at "
                            "{:.3g} m/s)",
                            kinetic, limits.energy_factor, energy_in_J, n ? s.id[fastest] : 0u, std::sqrt(std::max(0.0, v2max))));
  }
  return {};
}

}  // namespace

std::string check_numerics(const dem::Simulation& sim, const GuardLimits& limits, double energy_in_J) {
  const double kinetic = analysis::kinetic_energy(sim);  // collective in a decomposed run
  std::string problem = local_problem(sim, limits, energy_in_J, kinetic);
  // The same verdict and message on every rank: the lowest rank's problem.
  if (auto* exchange = sim.exchange()) problem = exchange->first_message(problem);
  return problem;
}

}  // namespace pebbledem::scenario
