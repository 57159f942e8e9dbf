#pragma once
// The free-exponent check: fit F = B (s - s0)^n with B, n and s0 all free. A Hertzian pebble has
// n = 3/2; seating, rotation or crushing asperities move n away from it.
#include "crushtest/crush_curve.h"
#include "crushtest/hertz_fit.h"

namespace pebbledem::crushtest {

struct PowerLawFit {
  double exponent = 1.5;        // n
  double prefactor = 0.0;       // B, N m^-n
  double contact_offset_m = 0.0;
  double r2 = 0.0;
  bool converged = false;
  int iterations = 0;           // Jacobian evaluations
};

// Levenberg-Marquardt from the Hertz fit (n = 3/2), over the same window; n is kept in [0.5, 5].
PowerLawFit fit_power_law(const CrushCurve& curve, const HertzFit& hertz);

}  // namespace pebbledem::crushtest
