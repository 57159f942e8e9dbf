// Strain energy to crush by the trapezoid rule.
#include <gtest/gtest.h>

#include "crushtest/strain_energy.h"
#include "curve_builders.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace crushtest_strain_energy_test {

using namespace pebbledem::crushtest;
using namespace pebbledem::crushtest::testing;

TEST(StrainEnergy, HertzCurveGivesTwoFifthsOfForceTimesTravel) {
  // Eq. 2 integrated: W = (2/5) F_c u_c. The trapezoid error on 400 steps of u^(3/2) is below 1e-5.
  HertzCurveSpec spec;
  const CrushCurve c = hertz_curve(spec);
  const double exact = 0.4 * c.force_N.back() * spec.crush_travel_m;
  EXPECT_NEAR(strain_energy_to_crush(c, spec.contact_m, c.size() - 1) / exact, 1.0, 1e-5);
  // Run-in samples before the contact carry noise; they must not count. Put junk there.
  CrushCurve noisy = c;
  for (int i = 0; i < 100; ++i) noisy.force_N[i] = 0.5;
  EXPECT_NEAR(strain_energy_to_crush(noisy, spec.contact_m, c.size() - 1) / exact, 1.0, 1e-5);
}

TEST(StrainEnergy, ContactBetweenSamplesAndBeforeTheRecord) {
  // A two-segment curve by hand: s0 at 0.5, samples (1, 2) and (2, 4): triangle 0.5*2*0.5 + trapezoid 3.
  CrushCurve c;
  c.travel_m = {0.0, 1.0, 2.0};
  c.force_N = {0.0, 2.0, 4.0};
  EXPECT_DOUBLE_EQ(strain_energy_to_crush(c, 0.5, 2), 0.5 + 3.0);
  // Contact before the first sample (a pre-load): from the first sample only, as the Zwick does.
  EXPECT_DOUBLE_EQ(strain_energy_to_crush(c, -1.0, 2), 1.0 + 3.0);
  // Backward jitter of the travel cancels: (0,0) (1,2) (0.9,2) (2,4) -> 1 - 0.2 + 3.3.
  CrushCurve j;
  j.travel_m = {0.0, 1.0, 0.9, 2.0};
  j.force_N = {0.0, 2.0, 2.0, 4.0};
  EXPECT_NEAR(strain_energy_to_crush(j, -1.0, 3), 1.0 - 0.2 + 3.3, 1e-12);
}

TEST(StrainEnergy, HertzEnergyBelowThePreload) {
  // F = A u^(3/2) up to F0: u0 = (F0/A)^(2/3) and W = (2/5) F0 u0 (exact, to rounding).
  const double A = 3e8, F0 = 0.3;
  EXPECT_NEAR(hertz_energy_below(F0, A), 0.4 * F0 * std::pow(F0 / A, 2.0 / 3.0), 1e-20);
  EXPECT_EQ(hertz_energy_below(0.0, A), 0.0);
  EXPECT_EQ(hertz_energy_below(-0.1, A), 0.0);
}

}  // namespace crushtest_strain_energy_test
}  // namespace
