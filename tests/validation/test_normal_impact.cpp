// Validation 1-2: elastic and damped normal impacts against Hertz theory (Chung & Ooi 2011
// tests 1-3; physics-notes 8.1). Tolerances: 1 % on contact duration and maximum overlap without
// damping, 2 % on the realised restitution with damping.
#include <gtest/gtest.h>

#include <cmath>

#include "dem_test_scenes.h"
#include "physics/hertz.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_normal_impact_test {

using namespace pebbledem;

namespace {

struct ImpactResult {
  double max_overlap = 0, contact_time = 0, max_force = 0, rebound_speed = 0;
};

// Two spheres approaching along x at +-v (or one sphere onto a wall at x = 0 when `wall`).
ImpactResult head_on(double R, double E, double nu, double rho, double v, double restitution, bool wall,
                     double dt) {
  dem::ParticleStore p;
  std::vector<dem::PlaneWall> walls;
  if (wall) {
    p.add({R * 1.001, 0, 0}, R, rho, E, nu);
    p.vx[0] = -v;
    // A wall 1000x stiffer than the sphere, as Chung & Ooi's rigid plane.
    walls.push_back({"wall", {1, 0, 0}, 0.0, 0.0, 1000 * E, nu, 0.0, true});
  } else {
    p.add({-R * 1.001, 0, 0}, R, rho, E, nu);
    p.add({R * 1.001, 0, 0}, R, rho, E, nu);
    p.vx[0] = v, p.vx[1] = -v;
  }
  scenes::SceneOptions o;
  o.restitution = restitution;
  o.timestep_s = dt;
  o.skin_m = 0.1 * R;
  auto sim = scenes::make_scene(std::move(p), std::move(walls), o);
  ImpactResult r;
  bool touched = false;
  double t_start = 0;
  for (int step = 0; step < 10'000'000; ++step) {
    sim.step();
    const auto& s = sim.particles();
    const double overlap = wall ? R - s.x[0] : 2 * R - (s.x[1] - s.x[0]);
    if (overlap > 0) {
      if (!touched) {
        touched = true;
        // Interpolate the start of contact within the step from the approach speed.
        t_start = sim.time() - overlap / (wall ? v : 2 * v);
      }
      r.max_overlap = std::max(r.max_overlap, overlap);
    } else if (touched) {
      const double speed = wall ? s.vx[0] : 0.5 * (s.vx[1] - s.vx[0]);
      r.contact_time = sim.time() - t_start + overlap / std::max(std::fabs(speed), 1e-30);
      r.rebound_speed = speed;
      break;
    }
  }
  return r;
}

}  // namespace

TEST(NormalImpact, TwoGlassSpheresMatchHertz) {
  // Chung & Ooi test 1, glass: R 10 mm, +-10 m/s: delta_max 274.1 um, t_c 40.3 us.
  const double R = 0.01, E = 48e9, nu = 0.2, rho = 2800, v = 10;
  const auto r = head_on(R, E, nu, rho, v, 1.0, false, 2e-8);
  const double E_star = physics::effective_modulus(E, nu, E, nu), R_star = R / 2;
  const double m_star = 0.5 * rho * 4.0 / 3.0 * M_PI * R * R * R;
  const double v_rel = 2 * v;
  const double delta = std::pow(15 * m_star * v_rel * v_rel / (16 * E_star * std::sqrt(R_star)), 0.4);
  const double t_c = 2.868 * std::pow(m_star * m_star / (R_star * E_star * E_star * v_rel), 0.2);
  EXPECT_NEAR(delta, 274.1e-6, 0.2e-6);  // the analytic reference itself
  EXPECT_NEAR(r.max_overlap / delta, 1.0, 0.01);
  EXPECT_NEAR(r.contact_time / t_c, 1.0, 0.01);
  EXPECT_NEAR(r.rebound_speed / v, 1.0, 1e-3);  // elastic: energy returned
}

TEST(NormalImpact, SphereOnRigidWallMatchesHertz) {
  // Chung & Ooi test 2, Al alloy: R 0.1 m, 0.2 m/s onto a rigid plane: delta_max 49.7 um, t_c 732 us.
  const double R = 0.1, E = 70e9, nu = 0.3, rho = 2699, v = 0.2;
  const auto r = head_on(R, E, nu, rho, v, 1.0, true, 2e-7);
  EXPECT_NEAR(r.max_overlap / 49.7e-6, 1.0, 0.01);
  EXPECT_NEAR(r.contact_time / 732e-6, 1.0, 0.01);
}

TEST(NormalImpact, RestitutionMatchesInputForLithiumPebbles) {
  // Li4SiO4 pebbles, R 0.25 mm, e in {0.1, 0.5, 0.9}: realised e within 2 % of the input.
  for (double e : {0.1, 0.5, 0.9}) {
    const auto pair = head_on(0.25e-3, 90e9, 0.24, 2400, 0.5, e, false, 5e-9);
    EXPECT_NEAR(pair.rebound_speed / 0.5, e, 0.02 * e) << "pebble pair, e = " << e;
    const auto wall = head_on(0.25e-3, 90e9, 0.24, 2400, 0.5, e, true, 5e-9);
    EXPECT_NEAR(wall.rebound_speed / 0.5, e, 0.02 * e) << "pebble on wall, e = " << e;
  }
}

}  // namespace validation_normal_impact_test
}  // namespace
