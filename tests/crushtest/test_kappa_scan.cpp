// The paper's kappa scan and its agreement with the least-squares fit.
#include <gtest/gtest.h>

#include "crushtest/curve_landmarks.h"
#include "crushtest/hertz_fit.h"
#include "crushtest/kappa_scan.h"
#include "curve_builders.h"
#include "physics/hertz.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace crushtest_kappa_scan_test {

using namespace pebbledem;
using namespace pebbledem::crushtest;
using namespace pebbledem::crushtest::testing;

namespace {
constexpr double kEBulk = 90e9, kNu = 0.24, kAnvilE = 210e9, kAnvilNu = 0.30;
double e_star(double kappa) { return physics::effective_modulus(kappa * kEBulk, kNu, kAnvilE, kAnvilNu); }
}  // namespace

TEST(KappaScan, CubicFitIsExactForACubic) {
  CrushCurve c;
  for (int i = 0; i <= 20; ++i) {
    const double x = i / 20.0;
    c.travel_m.push_back(1e-6 + 4e-6 * x);
    c.force_N.push_back(0.5 - x + 2 * x * x + 3 * x * x * x);
  }
  const auto k = fit_cubic(c, 0, 20);
  EXPECT_NEAR(k[0], 0.5, 1e-10);
  EXPECT_NEAR(k[1], -1.0, 1e-9);
  EXPECT_NEAR(k[2], 2.0, 1e-9);
  EXPECT_NEAR(k[3], 3.0, 1e-9);
}

TEST(KappaScan, AgreesWithLeastSquares) {
  // Curves of kappa 0.3, 0.55 and 0.8, with run-in or pre-load, 1 % noise: the scan (grid step
  // 0.001, cubic smoothing) and the least-squares fit agree within 3 %. Against the truth the
  // least squares are within 1 %, the scan within 4 % (over 30 seeds its rms error at 1 % noise is
  // 1.2 %, its bias below 0.3 %: 4 % is over 3 rms).
  for (double kappa : {0.3, 0.55, 0.8})
    for (double contact : {3e-6, -1.5e-6}) {
      HertzCurveSpec spec;
      spec.E_star_Pa = e_star(kappa);
      spec.contact_m = contact;
      spec.noise_N = 0.01 * prefactor(spec) * std::pow(spec.crush_travel_m, 1.5);
      const CrushCurve c = hertz_curve(spec);
      const CurveLandmarks m = find_landmarks(c);
      const KappaScan scan = scan_kappa(c, m, e_star);
      const HertzFit lsq = fit_hertz_least_squares(c, m);
      const double kappa_lsq = physics::pebble_modulus_from_effective(lsq.E_star_Pa, kNu, kAnvilE, kAnvilNu) / kEBulk;
      EXPECT_NEAR(scan.kappa / kappa_lsq, 1.0, 0.03) << kappa << " " << contact;
      EXPECT_NEAR(scan.kappa / kappa, 1.0, 0.04) << kappa << " " << contact;
      EXPECT_NEAR(kappa_lsq / kappa, 1.0, 0.01) << kappa << " " << contact;
      EXPECT_FALSE(scan.at_upper_limit);
      EXPECT_GT(scan.r2, 0.99);
      // Its contact is that of the shifted Hertz curve: within 5 % of the crush travel of the truth.
      EXPECT_NEAR(scan.contact_offset_m, contact, 0.05 * spec.crush_travel_m) << kappa << " " << contact;
    }
}

TEST(KappaScan, StopsAtOneAndSaysSo) {
  // A pebble stiffer than the bulk: the scan's grid ends at kappa = 1 and flags it.
  HertzCurveSpec spec;
  spec.E_star_Pa = e_star(1.3);
  const CrushCurve c = hertz_curve(spec);
  const KappaScan scan = scan_kappa(c, find_landmarks(c), e_star);
  EXPECT_DOUBLE_EQ(scan.kappa, 1.0);
  EXPECT_TRUE(scan.at_upper_limit);
}

}  // namespace crushtest_kappa_scan_test
}  // namespace
