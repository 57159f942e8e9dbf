#pragma once
// Least-squares fit of the paper's Eq. 2, F = (1/3) E* sqrt(d (s - s0)^3), to a crush curve.
// For a fixed contact offset s0 the model is linear in A = (1/3) E* sqrt(d), so the best A has a
// closed form and the residual is a function of s0 alone, minimised by a 1-D search around the
// detected contact. s0 may lie before the first sample (a curve recorded under a pre-load).
#include <cmath>
#include <cstddef>

#include "crushtest/crush_curve.h"
#include "crushtest/curve_landmarks.h"

namespace pebbledem::crushtest {

// The samples a fit sees (inclusive): from somewhat before the start of the load, so that the
// flat run-in pins the contact, to the crush point.
struct FitWindow {
  std::size_t first = 0;
  std::size_t last = 0;
};
FitWindow fit_window(const CurveLandmarks& marks);

struct HertzFit {
  double contact_offset_m = 0.0;  // s0
  double prefactor = 0.0;         // A in F = A (s - s0)^(3/2), N m^-3/2
  double E_star_Pa = 0.0;         // pebble-anvil effective modulus, 3 A / sqrt(d)
  double r2 = 0.0;                // coefficient of determination over the window
  FitWindow window;
  int evaluations = 0;
};

HertzFit fit_hertz_least_squares(const CrushCurve& curve, const CurveLandmarks& marks);

// 1 - SSR/SST over the window for F = A (s - s0)^n (0 before contact).
double power_law_r2(const CrushCurve& curve, const FitWindow& window, double s0, double A, double n);

// Eq. 2 with the fitted parameters: the model force at travel s.
inline double hertz_model_force(const HertzFit& fit, double s) {
  const double u = s - fit.contact_offset_m;
  return u > 0.0 ? fit.prefactor * u * std::sqrt(u) : 0.0;
}

}  // namespace pebbledem::crushtest
