// The time-step estimates of src/dem/timestep.h against closed forms: the Hertz contact duration
// against Chung & Ooi's analytic values (physics-notes 8.1, to their 3 printed digits) and the
// Rayleigh step against the dissertation's value for Li4SiO4 (physics-notes 6).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/timestep.h"
#include "physics/hertz.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_timestep_estimate_test {

using namespace pebbledem;

namespace {
double sphere_mass(double rho, double R) { return rho * 4.0 / 3.0 * std::numbers::pi * R * R * R; }
}  // namespace

TEST(TimestepEstimate, HertzContactDurationMatchesChungOoi) {
  // Test 1, glass spheres R 10 mm at +-10 m/s: t_c = 40.3 us.
  const double m = sphere_mass(2800, 0.01);
  EXPECT_NEAR(dem::hertz_contact_duration(m / 2, 0.005, physics::effective_modulus(48e9, 0.2, 48e9, 0.2), 20.0),
              40.3e-6, 0.1e-6);
  // Test 1, limestone: 54.2 us.
  const double ml = sphere_mass(2500, 0.01);
  EXPECT_NEAR(dem::hertz_contact_duration(ml / 2, 0.005, physics::effective_modulus(20e9, 0.25, 20e9, 0.25), 20.0),
              54.2e-6, 0.1e-6);
  // Test 3, alumina sphere R 2.5 mm on a rigid plane at 3.9 m/s: 6.10 us.
  EXPECT_NEAR(dem::hertz_contact_duration(sphere_mass(4000, 2.5e-3), 2.5e-3, 380e9 / (1 - 0.23 * 0.23), 3.9), 6.10e-6,
              0.02e-6);
}

TEST(TimestepEstimate, RayleighStepMatchesDissertation) {
  // Li4SiO4, R 0.25 mm, rho 2400, E 90 GPa, nu 0.24: 2.21e-7 s.
  EXPECT_NEAR(dem::rayleigh_timestep(0.25e-3, 2400, 90e9, 0.24), 2.21e-7, 0.01e-7);
}

TEST(TimestepEstimate, StiffestContactGoverns) {
  // Paper pebbles against steel walls at 1 m/s: both limits (20 % Rayleigh, 10 % Hertz) apply.
  dem::ParticleStore p;
  p.add({0, 0, 0}, 0.25e-3, 2400, 90e9, 0.24);
  std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.27, 0.2, true}};
  const auto e = dem::estimate_timestep(p, walls, 0.2, 1.0);
  const double t_wall = dem::hertz_contact_duration(p.mass[0], 0.25e-3, physics::effective_modulus(90e9, 0.24, 220e9, 0.27), 1.0);
  const double t_pair = dem::hertz_contact_duration(p.mass[0] / 2, 0.125e-3, physics::effective_modulus(90e9, 0.24, 90e9, 0.24), 1.0);
  EXPECT_DOUBLE_EQ(e.hertz_s, std::min(t_wall, t_pair));
  EXPECT_NEAR(e.hertz_s, 1.328e-6, 0.002e-6);  // pebble on steel, 1 m/s
  EXPECT_DOUBLE_EQ(e.chosen_s, std::min(0.2 * e.rayleigh_s, 0.1 * e.hertz_s));
}

}  // namespace validation_timestep_estimate_test
}  // namespace
