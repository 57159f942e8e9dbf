// One pebble end to end: kappa through the anvil, flags, Eq. 7.
#include <gtest/gtest.h>

#include <algorithm>

#include "crushtest/pebble_analysis.h"
#include "curve_builders.h"
#include "physics/hertz.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace crushtest_pebble_analysis_test {

using namespace pebbledem;
using namespace pebbledem::crushtest;
using namespace pebbledem::crushtest::testing;

namespace {
AnalysisSettings li4sio4() {
  AnalysisSettings s;
  s.material = *physics::find_material("li4sio4");
  return s;
}
bool has(const PebbleFit& f, const std::string& flag) { return std::find(f.flags.begin(), f.flags.end(), flag) != f.flags.end(); }
double e_star(double kappa, const AnalysisSettings& s) {
  return physics::effective_modulus(kappa * s.material.E_bulk_Pa, s.material.poisson_ratio, s.anvil.E_Pa, s.anvil.poisson_ratio);
}
}  // namespace

TEST(PebbleAnalysis, KappaThroughTheAnvilAndEq7) {
  const AnalysisSettings s = li4sio4();
  HertzCurveSpec spec;
  spec.E_star_Pa = e_star(0.6, s);
  const CrushCurve c = hertz_curve(spec);
  const PebbleFit f = analyse_pebble(c, s);
  EXPECT_NEAR(f.kappa, 0.6, 1e-6);  // exact data: to the fit's precision
  EXPECT_NEAR(f.E_pebble_Pa, 54e9, 1e-6 * 54e9);
  EXPECT_TRUE(f.flags.empty()) << f.flag_text();
  EXPECT_NEAR(f.crush_force_N, c.force_N.back(), 1e-12);
  EXPECT_NEAR(f.crush_travel_m, spec.crush_travel_m, 1e-10);
  EXPECT_NEAR(f.strain_energy_J, 0.4 * f.crush_force_N * spec.crush_travel_m, 1e-5 * f.strain_energy_J);
  EXPECT_NEAR(f.power_law.exponent, 1.5, 1e-3);
  // Eq. 7 by hand for two identical pebbles: E*_B = E / (2 (1 - nu^2)), R*_B = d/4.
  const double E_b = 54e9 / (2 * (1 - 0.24 * 0.24));
  const double expected = 1.94419 * std::pow(E_b, 0.4) * std::pow(0.5e-3 / 4, 0.2) * std::pow(f.strain_energy_J, 0.6);
  EXPECT_NEAR(f.bed_critical_force_N / expected, 1.0, 1e-5);  // C printed to 6 digits
  // The half-energy convention lowers it by 2^(3/5).
  AnalysisSettings half = s;
  half.energy_per_contact = physics::LabEnergyPerContact::half;
  EXPECT_NEAR(f.bed_critical_force_N / analyse_pebble(c, half).bed_critical_force_N, std::pow(2.0, 0.6), 1e-9);
}

TEST(PebbleAnalysis, KappaAboveOneIsFlaggedNotClipped) {
  const AnalysisSettings s = li4sio4();
  HertzCurveSpec spec;
  spec.E_star_Pa = e_star(1.4, s);
  const PebbleFit f = analyse_pebble(hertz_curve(spec), s);
  EXPECT_NEAR(f.kappa, 1.4, 1e-5);
  EXPECT_TRUE(has(f, kFlagKappaAbove1));
  // Stiffer than the anvil allows (E* above the anvil's own limit E_a / (1 - nu_a^2)): E is infinite.
  spec.E_star_Pa = 1.2 * s.anvil.E_Pa / (1 - s.anvil.poisson_ratio * s.anvil.poisson_ratio);
  const PebbleFit g = analyse_pebble(hertz_curve(spec), s);
  EXPECT_TRUE(std::isinf(g.kappa));
  EXPECT_TRUE(has(g, kFlagStifferThanAnvil));
  EXPECT_TRUE(std::isnan(g.bed_critical_force_N));
}

TEST(PebbleAnalysis, NonHertzianCurvesAreFlagged) {
  const AnalysisSettings s = li4sio4();
  HertzCurveSpec spec;
  // Linear (n = 1 would pass the default range [1, 2.5]; use n = 0.8, concave): exponent flag.
  const CrushCurve concave = hertz_curve(spec, [&](double u) { return u > 0 ? 5.0 * std::pow(u / spec.crush_travel_m, 0.8) : 0.0; });
  const PebbleFit f = analyse_pebble(concave, s);
  EXPECT_TRUE(has(f, kFlagNonHertzian)) << f.power_law.exponent;
  // A seating phase: 60 % of the travel at 3-5 % of the crush force, then a Hertz rise.
  const double uc = spec.crush_travel_m;
  const CrushCurve seated = hertz_curve(spec, [&](double u) {
    if (u <= 0) return 0.0;
    if (u < 0.6 * uc) return 0.2 + 0.1 * u / (0.6 * uc);
    return 0.3 + 6.0 * std::pow((u - 0.6 * uc) / (0.4 * uc), 1.5);
  });
  const PebbleFit g = analyse_pebble(seated, s);
  EXPECT_TRUE(has(g, kFlagLongSeating)) << g.seating_fraction;
  EXPECT_GT(g.seating_fraction, 0.6);
  // Force limit of the machine.
  AnalysisSettings limited = s;
  limited.force_limit_N = 0.5 * analyse_pebble(hertz_curve(spec), s).crush_force_N;
  EXPECT_TRUE(has(analyse_pebble(hertz_curve(spec), limited), kFlagForceLimit));
  // Poor fit: a two-stage curve with a plateau.
  const CrushCurve stepped = hertz_curve(spec, [&](double u) {
    if (u <= 0) return 0.0;
    return u < 0.5 * uc ? 3.0 * std::pow(u / (0.5 * uc), 1.5) : 3.0 + 3.0 * std::pow((u - 0.5 * uc) / (0.5 * uc), 4.0);
  });
  const PebbleFit h = analyse_pebble(stepped, s);
  EXPECT_TRUE(has(h, kFlagPoorFit)) << h.r2;
}

TEST(PebbleAnalysis, ScanMethodUsesTheScanResults) {
  AnalysisSettings s = li4sio4();
  s.method = FitMethod::scan;
  HertzCurveSpec spec;
  spec.E_star_Pa = e_star(0.45, s);
  const PebbleFit f = analyse_pebble(hertz_curve(spec), s);
  ASSERT_TRUE(f.scan);
  EXPECT_NEAR(f.kappa, 0.45, 0.45 * 0.02);  // grid step 0.001 plus cubic smoothing of an exact curve
  EXPECT_DOUBLE_EQ(f.kappa, f.scan->kappa);
  EXPECT_DOUBLE_EQ(f.E_pebble_Pa, f.kappa * 90e9);
}

}  // namespace crushtest_pebble_analysis_test
}  // namespace
