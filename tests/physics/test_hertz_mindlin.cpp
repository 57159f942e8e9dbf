// The Hertz-Mindlin evaluator itself (physics/hertz_mindlin.h), against its closed forms: the
// normal force k_n delta - gamma_n v_n, the tangential force and spring kept in the tangent plane,
// and the Coulomb cap. The engine keeps no normal force a pair (dem/contact_results.h), so these
// are the tests that can tell F_t's normal part from F_n.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/hertz_mindlin.h"

namespace {
namespace physics_hertz_mindlin_test {

using namespace pebbledem::physics;

// Bed A.1's pebble pair (E = 90 GPa, nu = 0.24, R = 0.25 mm, rho = 2400 kg/m3): E* = E / (2 (1 - nu^2)),
// G* = E / (4 (2 - nu)(1 + nu)), R* = R / 2, m* = m / 2.
ContactPair bed_pair() {
  const double E = 90e9, nu = 0.24, R = 0.25e-3, m = 2400.0 * 4.0 / 3.0 * M_PI * R * R * R;
  return {E / (2.0 * (1.0 - nu * nu)), E / (4.0 * (2.0 - nu) * (1.0 + nu)), 0.5 * R, std::sqrt(0.5 * m)};
}

// An oblique normal and a relative velocity with normal and tangential parts.
ContactGeometry oblique(double overlap) {
  ContactGeometry g{};
  const double nx = 0.36, ny = -0.48, nz = 0.8;  // unit
  g.nx = nx, g.ny = ny, g.nz = nz, g.overlap = overlap;
  g.vx = 0.01 - 0.02 * nx, g.vy = 0.03 - 0.02 * ny, g.vz = -0.004 - 0.02 * nz;
  return g;
}

double dot_n(const ContactGeometry& g, double x, double y, double z) { return x * g.nx + y * g.ny + z * g.nz; }

TEST(HertzMindlin, NormalForceIsHertzMinusDamping) {
  const ContactPair p = bed_pair();
  const ContactGeometry g = oblique(1e-6);
  const ContactLaw law{0.2, -1.0, false};
  TangentialHistory xi;
  const ContactForce f = evaluate_hertz_mindlin(g, p, law, xi, 1e-8);
  const double a = std::sqrt(p.R_star * g.overlap);
  const double k_n = 4.0 / 3.0 * p.E_star * a, S_n = 2.0 * p.E_star * a;
  const double v_n = dot_n(g, g.vx, g.vy, g.vz);
  const double expected = k_n * g.overlap - law.damping_factor * p.sqrt_m_star * std::sqrt(S_n) * v_n;
  // Tolerance 1e-12 relative: the same closed form in another order of operations; a wrong
  // exponent of delta (k_n delta^1/2 or ^2) or a dropped damping term is off by more than 1e-3.
  EXPECT_NEAR(f.normal, expected, 1e-12 * std::fabs(expected));
  EXPECT_GT(f.normal, 0.0);
}

// The tangential force and the spring stay in the tangent plane, sticking and sliding, even when
// the spring carried over from the last step leans out of it (the normal turned).
TEST(HertzMindlin, TangentialForceAndSpringStayInTheTangentPlane) {
  const ContactPair p = bed_pair();
  for (const double friction : {0.01, 1e3}) {  // sliding at once, sticking throughout
    ContactGeometry g = oblique(1e-6);
    const ContactLaw law{friction, -1.0, false};
    TangentialHistory xi{2e-8, -1e-8, 3e-8};  // partly along n
    for (int step = 0; step < 50; ++step) {
      const ContactForce f = evaluate_hertz_mindlin(g, p, law, xi, 1e-8);
      const double t = std::sqrt(f.tx * f.tx + f.ty * f.ty + f.tz * f.tz);
      const double s = std::sqrt(xi.x * xi.x + xi.y * xi.y + xi.z * xi.z);
      ASSERT_GT(t, 0.0);
      // 1e-14 of the magnitude: rounding of the projection; a spring not projected leans out by
      // 0.6 of its length here, a tangential velocity not stripped of v_n by 0.5.
      EXPECT_LT(std::fabs(dot_n(g, f.tx, f.ty, f.tz)), 1e-14 * t) << "friction " << friction << ", step " << step;
      EXPECT_LT(std::fabs(dot_n(g, xi.x, xi.y, xi.z)), 1e-14 * s) << "friction " << friction << ", step " << step;
      if (friction < 1.0) {  // sliding: the Coulomb cap, |F_t| = mu |F_n|
        EXPECT_NEAR(t, friction * std::fabs(f.normal), 1e-12 * t);
      } else {
        EXPECT_LT(t, friction * std::fabs(f.normal));
      }
    }
  }
}

}  // namespace physics_hertz_mindlin_test
}  // namespace
