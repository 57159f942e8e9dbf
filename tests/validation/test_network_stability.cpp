// Validation 8: the time-step bound of the loaded contact network (dem/network_stability.h).
//
// A Li4SiO4 pebble (d 0.5 mm) pinched between two fixed steel walls with an overlap of 2 um at
// each, no gravity, friction high enough that the contacts stick. Its linearised modes are known
// in closed form (S = tangent stiffness of one wall contact, arm c = r - delta/2, I = 2/5 m r^2):
//   normal (z):                    omega^2 = 2 S_n / m
//   sliding (x, y):                omega^2 = 2 S_t / m
//   rocking (rotation about x, y): omega^2 = 2 S_t c^2 / I, the stiffest (S_t/S_n = 0.86 here)
// and the damping rates likewise with gamma = damping_factor sqrt(m S). The estimator must find
// the rocking mode's omega and c within 1e-6 (a wrong lever arm, a missing factor 2 of the two
// contacts, or the pair instead of the wall mixing breaks that by far more). Then the dynamics:
// rocking the pebble with dt 10 % above the predicted critical step must blow up (velocity Verlet
// with the explicit damping of LIGGGHTS' form is unstable there), 10 % below it must die away.
// That pins both the stability formula omega^2 dt^2 + 2 c dt < 4 and the engine's integrator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem/network_stability.h"
#include "dem_test_scenes.h"
#include "physics/damping.h"
#include "physics/hertz.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_network_stability_test {

using namespace pebbledem;
using namespace pebbledem::scenes;

namespace {

constexpr double kRadius = 0.25e-3, kOverlap = 2e-6, kRestitution = 0.1;

dem::Simulation pinched_pebble(double dt) {
  dem::ParticleStore p;
  p.add({0.0, 0.0, kRadius - kOverlap}, kRadius, 2400, 90e9, 0.24);
  std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.3, 50.0, true},
                                    {"top", {0, 0, -1}, -(2 * kRadius - 2 * kOverlap), 0.0, 220e9, 0.3, 50.0, true}};
  SceneOptions o;
  o.restitution = kRestitution, o.friction = 50.0, o.timestep_s = dt, o.skin_m = 0.05 * kRadius;
  return make_scene(std::move(p), std::move(walls), o);
}

struct Modes {
  double omega, damping;
};

Modes rocking_mode() {
  dem::ParticleStore p;
  p.add({0, 0, 0}, kRadius, 2400, 90e9, 0.24);
  const double m = p.mass[0], I = 1.0 / pebbledem::dem::inverse_inertia(p.mass[0], p.radius[0]);
  const dem::PlaneWall steel{"w", {0, 0, 1}, 0, 0, 220e9, 0.3, 0.2, true};
  const double G_star = 1.0 / (p.shear_compliance[0] + steel.shear_compliance());
  const double S_t = 8.0 * G_star * std::sqrt(kRadius * kOverlap);
  const double c = kRadius - 0.5 * kOverlap;
  const double gamma_t = physics::damping_factor(kRestitution) * std::sqrt(m * S_t);
  return {std::sqrt(2.0 * S_t * c * c / I), 2.0 * gamma_t * c * c / I};
}

// Kinetic energy after rocking the pebble for `steps` steps from a small spin.
double rocking_energy_ratio(double dt, int steps) {
  const ScopedThreads one_thread(1);
  auto sim = pinched_pebble(dt);
  sim.particles().wy[0] = 1.0;  // rad/s: 0.25 mm/s at the contacts, far below slipping
  const double start = kinetic_energy(sim.particles());
  for (int k = 0; k < steps; ++k) sim.step();
  return kinetic_energy(sim.particles()) / start;
}

}  // namespace

TEST(NetworkStability, LeapfrogBoundSolvesTheQuadratic) {
  EXPECT_DOUBLE_EQ(dem::leapfrog_critical_timestep(1.0, 0.0), 2.0);  // undamped: omega dt < 2
  EXPECT_DOUBLE_EQ(dem::leapfrog_critical_timestep(0.0, 4.0), 0.5);  // pure damping: c dt < 2
  const double omega = 3.0e6, c = 5.0e6, dt = dem::leapfrog_critical_timestep(omega, c);
  EXPECT_NEAR(omega * omega * dt * dt + 2 * c * dt, 4.0, 1e-12);
}

TEST(NetworkStability, FindsTheRockingModeOfAPinchedPebble) {
  const ScopedThreads one_thread(1);
  auto sim = pinched_pebble(1e-9);
  sim.recompute_forces();
  const auto est = dem::estimate_network_stability(sim.particles(), sim.pair_contacts(), sim.wall_contacts(), sim.walls(),
                                                   sim.settings().forces);
  const Modes expected = rocking_mode();
  EXPECT_EQ(est.touching_contacts, 2u);
  EXPECT_NEAR(est.max_angular_frequency_rad_s / expected.omega, 1.0, 1e-6);
  EXPECT_NEAR(est.max_damping_rate_1_s / expected.damping, 1.0, 1e-6);
  std::printf("[ measured ] pinched pebble: omega %.4e rad/s (closed form %.4e), c %.4e 1/s (%.4e), critical dt %.4e s\n",
              est.max_angular_frequency_rad_s, expected.omega, est.max_damping_rate_1_s, expected.damping,
              est.critical_timestep_s);
}

TEST(NetworkStability, StepsAboveTheBoundBlowUpAndBelowDieAway) {
  const Modes m = rocking_mode();
  const double critical = dem::leapfrog_critical_timestep(m.omega, m.damping);
  const double below = rocking_energy_ratio(0.9 * critical, 400);
  const double above = rocking_energy_ratio(1.1 * critical, 400);
  std::printf("[ measured ] rocking 400 steps: kinetic energy x %.3g at 0.9 dt_crit, x %.3g at 1.1 dt_crit (dt_crit %.4e s)\n",
              below, above, critical);
  EXPECT_LT(below, 1e-3);
  EXPECT_GT(above, 1e3);
}

}  // namespace validation_network_stability_test
}  // namespace
