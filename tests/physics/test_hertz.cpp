// Hertz and crush-criterion functions against the closed-form values of physics-notes 8.2.
#include <gtest/gtest.h>

#include "physics/crush_criterion.h"
#include "physics/hertz.h"
#include "physics/materials.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace physics_hertz_test {

using namespace pebbledem::physics;

TEST(Hertz, PlatenCrushMatchesClosedForm) {
  // d = 0.5 mm, E_p 90 GPa, nu_p 0.24, anvil 220 GPa / 0.27: E*_lab = 68.1 GPa, F(5 um) = 5.67 N.
  const double E_star = effective_modulus(90e9, 0.24, 220e9, 0.27);
  EXPECT_NEAR(E_star, 68.1e9, 0.05e9);
  EXPECT_NEAR(platen_crush_force(E_star, 0.5e-3, 5e-6), 5.67, 0.01);
  EXPECT_NEAR(platen_crush_force(E_star, 0.5e-3, 8e-6), 11.5, 0.05);
}

TEST(Hertz, PlatenFormIsTwoHertzContactsInSeries) {
  // Eq. 2 is Eq. 1 with R* = d/2 and delta = s/2: F must agree to rounding.
  const double E_star = 50e9, d = 0.5e-3, s = 6e-6;
  EXPECT_NEAR(platen_crush_force(E_star, d, s), hertz_force(E_star, d / 2, s / 2), 1e-12);
}

TEST(Hertz, ModulusInversionRoundTrips) {
  const double E_star = effective_modulus(49e9, 0.24, 220e9, 0.27);
  EXPECT_NEAR(pebble_modulus_from_effective(E_star, 0.24, 220e9, 0.27), 49e9, 1.0);
  EXPECT_TRUE(std::isinf(pebble_modulus_from_effective(1e15, 0.24, 220e9, 0.27)));
}

TEST(CrushCriterion, ConstantAndPublishedValue) {
  EXPECT_NEAR(crush_constant(), 1.94419, 1e-5);
  // E 90 GPa, nu 0.24 pebble-pebble: E* = 47.76 GPa, R* = 0.125 mm, W = 20.9 uJ -> 9.37 N.
  const double E_star = effective_modulus(90e9, 0.24, 90e9, 0.24);
  EXPECT_NEAR(E_star, 47.76e9, 0.01e9);
  EXPECT_NEAR(critical_contact_force(E_star, 0.125e-3, 20.9e-6), 9.37, 0.01);
  EXPECT_NEAR(critical_contact_force(E_star, 0.125e-3, bed_contact_energy(20.9e-6, LabEnergyPerContact::half)), 6.18, 0.01);
}

TEST(CrushCriterion, Eq7EqualsNumericalEq4To6) {
  // Integrate Eq. 1 numerically up to delta_c where the energy equals W, then evaluate Eq. 1.
  const double E_star = 30e9, R_star = 0.2e-3, W = 15e-6;
  double delta = 0.0, energy = 0.0;
  const double step = 1e-10;
  while (energy < W) {
    const double f0 = hertz_force(E_star, R_star, delta), f1 = hertz_force(E_star, R_star, delta + step);
    energy += 0.5 * (f0 + f1) * step;
    delta += step;
  }
  EXPECT_NEAR(delta, critical_overlap(E_star, R_star, W), 2 * step);
  EXPECT_NEAR(hertz_force(E_star, R_star, delta) / critical_contact_force(E_star, R_star, W), 1.0, 1e-4);
  EXPECT_NEAR(hertz_strain_energy(E_star, R_star, delta) / W, 1.0, 1e-4);
}

TEST(Materials, PresetsExist) {
  ASSERT_TRUE(find_material("li4sio4"));
  EXPECT_DOUBLE_EQ(find_material("li4sio4")->E_bulk_Pa, 90e9);
  EXPECT_DOUBLE_EQ(find_material("li2tio3")->E_bulk_Pa, 124e9);
  EXPECT_FALSE(find_material("unobtainium"));
}

}  // namespace physics_hertz_test
}  // namespace
