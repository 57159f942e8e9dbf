// Least-squares fit of Eq. 2 with a free contact offset, and the free-exponent fit.
#include <gtest/gtest.h>

#include "crushtest/curve_landmarks.h"
#include "crushtest/hertz_fit.h"
#include "crushtest/power_law_fit.h"
#include "curve_builders.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace crushtest_hertz_fit_test {

using namespace pebbledem::crushtest;
using namespace pebbledem::crushtest::testing;

namespace {
HertzFit fit(const CrushCurve& c) { return fit_hertz_least_squares(c, find_landmarks(c)); }

double ssr(const CrushCurve& c, const FitWindow& w, double s0, double A) {
  double sum = 0.0;
  for (std::size_t i = w.first; i <= w.last; ++i) {
    const double u = c.travel_m[i] - s0;
    const double r = c.force_N[i] - (u > 0 ? A * std::pow(u, 1.5) : 0.0);
    sum += r * r;
  }
  return sum;
}
}  // namespace

TEST(HertzFit, NoiselessCurveIsRecoveredExactly) {
  // Exact data: E* within 1e-6 relative and the contact within 1e-4 of the sample spacing.
  HertzCurveSpec spec;
  const HertzFit f = fit(hertz_curve(spec));
  EXPECT_NEAR(f.E_star_Pa / spec.E_star_Pa, 1.0, 1e-6);
  EXPECT_NEAR(f.contact_offset_m, spec.contact_m, 1e-4 * spec.crush_travel_m / spec.points_to_crush);
  EXPECT_NEAR(f.r2, 1.0, 1e-10);
}

TEST(HertzFit, ContactBeforeTheFirstSampleOfAPreloadedRecord) {
  // 2 um of overlap before the record starts (about 1.6 N pre-load): s0 < 0 must be found.
  HertzCurveSpec spec;
  spec.contact_m = -2e-6;
  const HertzFit f = fit(hertz_curve(spec));
  EXPECT_NEAR(f.contact_offset_m, -2e-6, 1e-10);
  EXPECT_NEAR(f.E_star_Pa / spec.E_star_Pa, 1.0, 1e-6);
  // A large pre-load, contact a whole crush travel before the record: found by widening the search.
  spec.contact_m = -6e-6;
  spec.crush_travel_m = 12e-6;
  const HertzFit g = fit(hertz_curve(spec));
  EXPECT_NEAR(g.contact_offset_m, -6e-6, 1e-10);
  EXPECT_NEAR(g.E_star_Pa / spec.E_star_Pa, 1.0, 1e-6);
}

TEST(HertzFit, NoisyCurveWithinOnePercentAndTheResidualIsMinimal) {
  HertzCurveSpec spec;
  spec.noise_N = 0.01 * prefactor(spec) * std::pow(spec.crush_travel_m, 1.5);
  const CrushCurve c = hertz_curve(spec);
  const HertzFit f = fit(c);
  // 1 % noise on 400 samples: E* within 1 % (its standard error is about 0.2 %).
  EXPECT_NEAR(f.E_star_Pa / spec.E_star_Pa, 1.0, 0.01);
  EXPECT_GT(f.r2, 0.998);  // 1 - noise variance / force variance over the window
  // The fit is a minimum of the sum of squares in both A and s0: any nearby point is worse.
  const double best = ssr(c, f.window, f.contact_offset_m, f.prefactor);
  const double ds = spec.crush_travel_m * 1e-3;
  for (double fa : {0.995, 1.0, 1.005})
    for (double s : {-ds, 0.0, ds})
      if (fa != 1.0 || s != 0.0) {
        EXPECT_GT(ssr(c, f.window, f.contact_offset_m + s, f.prefactor * fa), best);
      }
}

TEST(PowerLawFit, FindsTheExponentOfNonHertzianCurves) {
  // F = B u^n for n = 1.5, 1.0 and 2.2: the free exponent is recovered within 0.01 on exact data.
  for (double n : {1.5, 1.0, 2.2}) {
    HertzCurveSpec spec;
    const double B = 5.0 / std::pow(spec.crush_travel_m, n);  // 5 N at the crush
    const CrushCurve c = hertz_curve(spec, [&](double u) { return u > 0 ? B * std::pow(u, n) : 0.0; });
    const HertzFit h = fit(c);
    const PowerLawFit p = fit_power_law(c, h);
    EXPECT_TRUE(p.converged);
    EXPECT_NEAR(p.exponent, n, 0.01) << n;
    EXPECT_NEAR(p.contact_offset_m, spec.contact_m, 0.02 * spec.crush_travel_m) << n;
    EXPECT_GT(p.r2, 0.99999) << n;
    if (n != 1.5) {
      EXPECT_LT(h.r2, p.r2);
    }
  }
}

}  // namespace crushtest_hertz_fit_test
}  // namespace
