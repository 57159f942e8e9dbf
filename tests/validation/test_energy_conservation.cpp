// Validation 5: no damping, no friction, no walls, no gravity, a box periodic on all three axes:
// total energy (kinetic + Hertz elastic (8/15) E* sqrt(R*) delta^(5/2) of every touching pair,
// recomputed from the positions) conserved to 1e-6 relative over 100,000 steps, and linear
// momentum to round-off.
//
// A gas of 300 Li4SiO4 pebbles (R 0.25 mm) at packing fraction 0.35, velocity components uniform
// in +-0.6 m/s: about 2,000 impacts, many across the periodic faces, ~40 neighbour rebuilds and
// two spatial re-sorts. Velocity Verlet is symplectic: its energy error stays bounded (it
// oscillates with the contacts in progress) instead of drifting, and scales as (dt/t_c)^2: the
// time step is 4e-9 s, 1/300 of the shortest impacts (t_c ~ 1.3 us at 1 m/s). Measured: max
// |dE|/E 2-3e-7 for three seeds (1e-8 s gives 2e-6, 5e-9 s 5-6e-7), sampled every 10 steps.
// A force that is not the exact derivative of the energy (a wrong exponent or factor, an image
// counted twice, a periodic contact seen from one side only) breaks it by orders of magnitude.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "dem/pair_normal_force.h"
#include "dem_test_scenes.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_energy_conservation_test {

using namespace pebbledem;
using namespace pebbledem::scenes;
using dem::Vec3;

namespace {

constexpr double kR = 0.25e-3;

dem::Simulation make_gas(std::size_t n, double packing_fraction, double max_speed, double dt, std::uint64_t seed) {
  const double volume = static_cast<double>(n) * 4.0 / 3.0 * M_PI * kR * kR * kR / packing_fraction;
  const double L = std::cbrt(volume);
  stats::RandomStream rng(seed);
  dem::ParticleStore p;
  std::vector<Vec3> placed;
  while (placed.size() < n) {
    const Vec3 c{rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, L)};
    bool free = true;
    for (const Vec3& q : placed) {
      Vec3 d = c - q;
      // Minimum image: no overlap across the periodic faces either.
      d.x -= L * std::round(d.x / L), d.y -= L * std::round(d.y / L), d.z -= L * std::round(d.z / L);
      if (dot(d, d) < (2 * kR) * (2 * kR)) {
        free = false;
        break;
      }
    }
    if (!free) continue;
    placed.push_back(c);
    const std::size_t i = p.add(c, kR, 2400, 90e9, 0.24);
    set_velocity(p, i, {rng.uniform(-1, 1) * max_speed, rng.uniform(-1, 1) * max_speed, rng.uniform(-1, 1) * max_speed});
  }
  // Zero total momentum (the box then does not drift).
  const Vec3 mean = (1.0 / static_cast<double>(n)) * linear_momentum(p);
  for (std::size_t i = 0; i < n; ++i) set_velocity(p, i, velocity(p, i) - (1.0 / p.mass[i]) * mean);
  dem::Domain domain;
  domain.lo = {0, 0, 0}, domain.hi = {L, L, L}, domain.periodic = {true, true, true};
  SceneOptions o;
  o.friction = 0.0, o.restitution = 1.0, o.gravity_z = 0.0, o.timestep_s = dt, o.skin_m = 0.1 * kR;
  return make_scene(std::move(p), {}, o, domain);
}

}  // namespace

TEST(EnergyConservation, PeriodicGasConservesEnergyOver100kSteps) {
  // Measured on one core of the development machine (Release, shared): 2.8-3.0 s.
  const ScopedThreads one_thread(1);
  const auto start = std::chrono::steady_clock::now();
  auto sim = make_gas(300, 0.35, 0.6, 4e-9, 20240611);
  const auto& s = sim.particles();
  const double e0 = kinetic_energy(s) + elastic_energy(sim);
  const Vec3 p0 = linear_momentum(s);
  double momentum_scale = 0;  // sum of |m v|: what round-off in the momentum is relative to
  for (std::size_t i = 0; i < s.size(); ++i) momentum_scale += s.mass[i] * norm(velocity(s, i));
  double worst = 0, worst_momentum = 0;
  std::size_t contact_steps = 0;
  for (int step = 1; step <= 100'000; ++step) {
    sim.step();
    if (step % 10 == 0) {
      const double e = kinetic_energy(s) + elastic_energy(sim);
      worst = std::max(worst, std::fabs(e - e0) / e0);
      worst_momentum = std::max(worst_momentum, norm(linear_momentum(s) - p0) / momentum_scale);
      const auto& pc = sim.pair_contacts();
      for (std::size_t k = 0; k < pc.size(); ++k) contact_steps += dem::pair_normal_force(s, pc, k) > 0.0;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ measured ] %zu pebbles, 100000 steps in %.1f s: max |dE|/E %.2e, max |dp|/sum|mv| %.2e, "
              "%llu rebuilds, %zu touching pairs summed over samples (every 10 steps)\n",
              s.size(), seconds, worst, worst_momentum, static_cast<unsigned long long>(sim.rebuild_count()), contact_steps);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_momentum, 1e-12);
  EXPECT_GT(sim.rebuild_count(), 20u);
  EXPECT_GT(contact_steps, 5000u);  // the gas really collides
}

}  // namespace validation_energy_conservation_test
}  // namespace
