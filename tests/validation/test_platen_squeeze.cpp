// Validation 4: a pebble squeezed slowly between two platens (the single-pebble crush test of the
// paper, section 1.1 of physics-notes): the platen force against its travel s from first contact
// follows Eq. 2, F = (1/3) E* sqrt(d s^3), within 1 %, with E* the pebble-anvil modulus.
//
// Li4SiO4 pebble d 0.5 mm (90 GPa, 0.24) between steel anvils (220 GPa, 0.27), the top anvil
// driven down at 5 mm/s, damping on (e 0.1), no gravity. Each contact carries the same force
// and overlap s/2 with R* = R (a wall is R -> infinity), so Eq. 2 is Eq. 1 twice over: a wrong
// wall R* (R/2 gives -29 %), pebble-pebble instead of pebble-anvil E* (-30 %), or an uneven split
// breaks it. Quasi-static: the damping force is below 0.3 % of F from s = 1 um on, and the pebble's
// inertia negligible (oscillation period ~1 us against a 1.6 ms squeeze).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem_test_scenes.h"
#include "physics/hertz.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_platen_squeeze_test {

using namespace pebbledem;
using namespace pebbledem::scenes;

TEST(PlatenSqueeze, ForceFollowsEquation2) {
  const ScopedThreads one_thread(1);
  const double d = 0.5e-3, R = 0.5 * d, speed = 5e-3, dt = 2e-8;
  dem::ParticleStore p;
  p.add({1e-3, -2e-3, R}, R, 2400, 90e9, 0.24);  // touching both anvils, at rest
  std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.27, 0.2, true},
                                    {"platen", {0, 0, -1}, -2 * R, speed, 220e9, 0.27, 0.2, true}};
  SceneOptions o;
  o.restitution = 0.1, o.friction = 0.2, o.timestep_s = dt, o.skin_m = 0.02 * R;
  auto sim = make_scene(std::move(p), std::move(walls), o);
  const double E_star = physics::effective_modulus(90e9, 0.24, 220e9, 0.27);
  EXPECT_NEAR(E_star, 68.1e9, 0.05e9);  // physics-notes 8.2
  const int platen = sim.wall_index("platen"), bottom = sim.wall_index("bottom");
  const double start = sim.walls()[static_cast<std::size_t>(platen)].offset;
  double worst = 0, worst_balance = 0;
  int checked = 0;
  double next_check = 1e-6;
  while (next_check <= 8e-6 + 1e-12) {
    sim.step();
    const double travel = sim.walls()[static_cast<std::size_t>(platen)].offset - start;
    if (travel < next_check) continue;
    const double F = sim.wall_loads()[static_cast<std::size_t>(platen)].normal;
    const double F_bottom = sim.wall_loads()[static_cast<std::size_t>(bottom)].normal;
    const double expected = physics::platen_crush_force(E_star, d, travel);
    SCOPED_TRACE(testing::Message() << "travel " << travel * 1e6 << " um: F " << F << " N, Eq. 2 " << expected << " N");
    EXPECT_NEAR(F / expected, 1.0, 0.01);
    EXPECT_NEAR(F_bottom / F, 1.0, 0.01);  // the pebble passes the load on: quasi-static
    worst = std::max(worst, std::fabs(F / expected - 1));
    worst_balance = std::max(worst_balance, std::fabs(F_bottom / F - 1));
    ++checked;
    next_check += 1e-6;
  }
  EXPECT_EQ(checked, 8);
  // At 5 um and 8 um, the values of physics-notes 8.2: 5.67 N and 11.5 N.
  EXPECT_NEAR(physics::platen_crush_force(E_star, d, 5e-6), 5.67, 0.01);
  std::printf("[ measured ] platen squeeze 1-8 um: worst |F/Eq.2 - 1| %.2e, worst |F_bottom/F_platen - 1| %.2e, "
              "%llu steps\n",
              worst, worst_balance, static_cast<unsigned long long>(sim.step_count()));
}

}  // namespace validation_platen_squeeze_test
}  // namespace
