// Validation 7: a settled bed stays settled, and its momentum balances the wall reactions.
//
// 300 pebbles (R 0.5 mm) poured under gravity from a loose jittered lattice onto a bottom wall in
// a box periodic in x and y, friction 0.2 (pebbles and wall), strong damping (e 0.1, as Van Lew's
// beds). The pebbles are soft (E 100 MPa) so that a 2 us step (15 % of Rayleigh) resolves the
// contacts and settling takes seconds of CPU, not minutes; the static overlaps stay below 1e-3 R,
// so the contact mechanics are those of a stiff bed in miniature. Without rolling resistance (off
// by default) a rattler can roll or twist on a flat face for ever, so the settling zeroes all
// velocities and spins up to three times once the kinetic energy is below 1e-4 N m g R (as a
// packing procedure would), and ends when it is below 1e-9 N m g R. Then the bed is run 20,000
// steps more with a forced neighbour rebuild (and spatial re-sort) every 1,000 steps:
// - no drift: no pebble moves by more than 1e-4 R. Measured 5e-6..2e-5 R for three seeds (the
//   residual elastic vibration). The frictional contacts hold the bed by their tangential springs:
//   with the history zeroed at each rebuild (a history lost or mis-assigned at a rebuild or
//   re-sort), the same beds creep by 7e-3..1.2e-2 R and the bottom load is off by 2.5-3.5 %;
// - momentum balance: the bottom wall's normal load (Simulation::wall_loads) equals the bed's
//   weight within 1 % (the periodic sides carry nothing; measured 1e-5..6e-5), and its
//   tangential load is below 1 % of the weight.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "dem_test_scenes.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_settled_bed_test {

using namespace pebbledem;
using namespace pebbledem::scenes;
using dem::Vec3;

namespace {

constexpr double kR = 0.5e-3, kG = 9.81;

dem::Simulation make_bed() {
  // A loose lattice, 5 x 5 per layer at 2.2 R spacing, 12 layers, jittered.
  const int per_side = 5, layers = 12;
  const double spacing = 2.2 * kR, L = per_side * spacing;
  stats::RandomStream rng(7);
  dem::ParticleStore p;
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < per_side; ++j)
      for (int i = 0; i < per_side; ++i) {
        const Vec3 c{(i + 0.5) * spacing + rng.uniform(-0.08, 0.08) * kR, (j + 0.5) * spacing + rng.uniform(-0.08, 0.08) * kR,
                     kR * 1.1 + k * spacing};
        p.add(c, kR, 2400, 1e8, 0.24);
      }
  dem::Domain domain;
  domain.lo = {0, 0, -kR}, domain.hi = {L, L, 40 * kR}, domain.periodic = {true, true, false};
  std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.27, 0.2, true}};
  SceneOptions o;
  o.friction = 0.2, o.restitution = 0.1, o.gravity_z = -kG, o.timestep_s = 2e-6, o.skin_m = 0.1 * kR;
  return make_scene(std::move(p), std::move(walls), o, domain);
}

}  // namespace

TEST(SettledBed, StaysSettledAndBalancesItsWeight) {
  const ScopedThreads one_thread(1);
  const auto start = std::chrono::steady_clock::now();
  auto sim = make_bed();
  const auto& s = sim.particles();
  double weight = 0;
  for (std::size_t i = 0; i < s.size(); ++i) weight += s.mass[i] * kG;
  const double energy_scale = weight * kR;  // N m g R

  // Settle: until the kinetic energy is below 1e-9 N m g R (checked every 1000 steps), zeroing
  // the velocities of rattlers (of all pebbles) up to three times on the way.
  int settle_steps = 0, quenches = 0, last_quench = 0;
  double ke = kinetic_energy(s);
  while (settle_steps < 400'000) {
    for (int k = 0; k < 1000; ++k) sim.step();
    settle_steps += 1000;
    ke = kinetic_energy(s);
    if (ke < 1e-9 * energy_scale && settle_steps >= 50'000) break;
    if (ke < 1e-4 * energy_scale && quenches < 3 && settle_steps - last_quench >= 20'000) {
      for (std::size_t i = 0; i < s.size(); ++i) set_velocity(sim.particles(), i, {}), set_spin(sim.particles(), i, {});
      ++quenches, last_quench = settle_steps;
    }
  }
  ASSERT_LT(ke, 1e-9 * energy_scale) << "not settled after " << settle_steps << " steps";

  // Hold: 20,000 steps, a forced rebuild and re-sort every 1,000.
  sim.settings().sort_every_rebuilds = 1;
  std::vector<Vec3> reference(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) reference[s.id[i]] = position(s, i);
  const std::uint64_t rebuilds_before = sim.rebuild_count();
  double worst_balance = 0, worst_shear = 0, max_ke = 0;
  for (int k = 1; k <= 20'000; ++k) {
    if (k % 1000 == 0) sim.invalidate_neighbors();
    sim.step();
    if (k % 100 == 0) {
      const auto& load = sim.wall_loads()[0];
      worst_balance = std::max(worst_balance, std::fabs(load.normal / weight - 1));
      const dem::Vec3 shear = sim.wall_shear_loads()[0];
      worst_shear = std::max(worst_shear, std::hypot(shear.x, shear.y) / weight);
      max_ke = std::max(max_ke, kinetic_energy(s));
    }
  }
  double drift = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    Vec3 d = position(s, i) - reference[s.id[i]];
    // Periodic axes: a pebble sitting on a face may have been wrapped.
    const double L = sim.domain().length(0);
    d.x -= L * std::round(d.x / L), d.y -= L * std::round(d.y / L);
    drift = std::max(drift, norm(d));
  }
  double top = 0;
  for (std::size_t i = 0; i < s.size(); ++i) top = std::max(top, s.z[i] + kR);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ measured ] %zu pebbles settled in %d steps (bed height %.2f R); hold 20000 steps, %llu rebuilds: "
              "max drift %.2e R, max |bottom load/weight - 1| %.2e, max shear/weight %.2e, max KE/(NmgR) %.2e; "
              "%.1f s\n",
              s.size(), settle_steps, top / kR, static_cast<unsigned long long>(sim.rebuild_count() - rebuilds_before),
              drift / kR, worst_balance, worst_shear, max_ke / energy_scale, seconds);
  EXPECT_LT(drift, 1e-4 * kR);
  EXPECT_LT(worst_balance, 0.01);
  EXPECT_LT(worst_shear, 0.01);
  EXPECT_GE(sim.rebuild_count() - rebuilds_before, 20u);
}

}  // namespace validation_settled_bed_test
}  // namespace
