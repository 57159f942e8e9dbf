// Validation 12: non-viscous ("local") damping, dem::ForceSettings::local_damping (alpha), the
// packing's damping ([pack] local_damping). Each component of a pebble's force loses alpha times its
// magnitude in the direction of the pebble's velocity, so the analytic answers are:
// - a pebble thrown up under gravity decelerates at g (1 + alpha) while it rises and falls back at
//   g (1 - alpha) (velocity Verlet is exact for constant accelerations: 1e-12 relative);
// - a pebble striking a wall head-on with elastic contacts (no viscous damping) feels
//   (1 + alpha) F on the way in and (1 - alpha) F on the way out, whatever the force law, so its
//   rebound speed is v0 sqrt((1 - alpha) / (1 + alpha)): 0.7338 v0 for alpha = 0.3. The sign of the
//   velocity at the half step lags the turning point by one step, a 1e-4 relative error at 1,000
//   steps a contact; tolerance 0.2 %. Damping of the wrong sign, or on the wrong velocity, breaks both.
// - alpha = 0 is the undamped run, bit for bit.
#include <gtest/gtest.h>

#include <cmath>

#include "dem_test_scenes.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_local_damping_test {

using namespace pebbledem;
using namespace pebbledem::scenes;

namespace {

constexpr double kR = 0.25e-3, kRho = 2400, kE = 90e9, kNu = 0.24, kG = 9.81;

dem::Simulation free_pebble(double alpha, double vz0) {
  dem::ParticleStore p;
  p.add({0, 0, 0}, kR, kRho, kE, kNu);
  p.vz[0] = vz0;
  SceneOptions o;
  o.gravity_z = -kG, o.timestep_s = 1e-6, o.skin_m = 0.1 * kR, o.local_damping = alpha;
  return make_scene(std::move(p), {}, o);
}

}  // namespace

TEST(LocalDamping, ARisingPebbleDeceleratesAtGTimesOnePlusAlphaAndFallsAtGTimesOneMinusAlpha) {
  const ScopedThreads one_thread(1);
  const double alpha = 0.4, v0 = 0.05, dt = 1e-6;
  {
    dem::Simulation sim = free_pebble(alpha, v0);
    const int steps = 1000;  // 1 ms: still rising at the end (it stops after 3.6 ms)
    for (int k = 0; k < steps; ++k) sim.step();
    const double expected = v0 - kG * (1.0 + alpha) * steps * dt;
    ASSERT_GT(expected, 0.0);
    EXPECT_NEAR(sim.particles().vz[0], expected, 1e-12 * v0);
  }
  {
    dem::Simulation sim = free_pebble(alpha, -v0);
    const int steps = 1000;
    for (int k = 0; k < steps; ++k) sim.step();
    EXPECT_NEAR(sim.particles().vz[0], -v0 - kG * (1.0 - alpha) * steps * dt, 1e-12 * v0);
  }
}

TEST(LocalDamping, AHeadOnImpactReboundsAtTheSquareRootOfOneMinusAlphaOverOnePlusAlpha) {
  const ScopedThreads one_thread(1);
  const double v0 = 0.1;
  const auto rebound = [&](double alpha) {
    dem::ParticleStore p;
    p.add({0, 0, 1.01 * kR}, kR, kRho, kE, kNu);
    p.vz[0] = -v0;
    std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.27, 0.0, true}};
    SceneOptions o;  // restitution 1: no viscous damping; no gravity
    // Hertz contact of this pebble on steel at 0.1 m/s lasts about 2.6 us: 1e-9 s steps resolve
    // it by some 2,600 steps.
    o.timestep_s = 1e-9, o.skin_m = 0.1 * kR, o.local_damping = alpha;
    dem::Simulation sim = make_scene(std::move(p), std::move(walls), o);
    // Until it has left the wall again: 2.5 um of approach and the contact, well under 40 us.
    while (!(sim.particles().vz[0] > 0 && sim.particles().z[0] > 1.005 * kR) && sim.time() < 1e-4) sim.step();
    return sim.particles().vz[0];
  };
  EXPECT_NEAR(rebound(0.0), v0, 2e-3 * v0);
  for (double alpha : {0.3, 0.7}) {
    const double expected = v0 * std::sqrt((1.0 - alpha) / (1.0 + alpha));
    EXPECT_NEAR(rebound(alpha), expected, 2e-3 * expected) << "alpha = " << alpha;
  }
}

}  // namespace validation_local_damping_test
}  // namespace
