#pragma once
// The paper's own fit (Van Lew et al. 2015, section 3.2; the experimenter's k-finder.py, physics
// notes 1.2): smooth the curve up to the crush with a cubic polynomial, then scan kappa over a grid
// in (0, 1] and keep the kappa whose Hertz curve, shifted to carry the smoothed force at the start
// of the comparison (the pre-load), is closest to the smoothed curve in the L2 norm. Differences
// from k-finder.py, and why, are in docs/crush-analysis.md.
#include <array>
#include <functional>

#include "crushtest/crush_curve.h"
#include "crushtest/curve_landmarks.h"
#include "crushtest/hertz_fit.h"

namespace pebbledem::crushtest {

struct KappaScanSettings {
  int steps = 1000;                 // kappa = j / steps, j = 1..steps (k-finder.py: 1000 in [0.01, 1])
  int evaluation_points = 1001;     // points on [s_start, s_crush] where the curves are compared
  double start_fraction = 0.02;     // the comparison starts where the force reaches this fraction of the crush force
};

struct KappaScan {
  double kappa = 0.0;
  double E_star_Pa = 0.0;
  double contact_offset_m = 0.0;  // s_start - delta0: where the shifted Hertz curve starts
  double start_force_N = 0.0;     // smoothed force at the start of the comparison (the pre-load)
  double r2 = 0.0;                // of the resulting Eq. 2 curve against the raw samples
  bool at_upper_limit = false;    // the best kappa is the top of the grid: the pebble may be stiffer
  FitWindow window;
};

// e_star_of_kappa maps kappa to the pebble-anvil E* (it holds E_bulk and the elastic constants).
KappaScan scan_kappa(const CrushCurve& curve, const CurveLandmarks& marks,
                     const std::function<double(double)>& e_star_of_kappa, const KappaScanSettings& settings = {});

// Least-squares cubic through the samples [first, last]: coefficients of 1, x, x^2, x^3 in the
// variable x = (s - s_first) / (s_last - s_first).
std::array<double, 4> fit_cubic(const CrushCurve& curve, std::size_t first, std::size_t last);

}  // namespace pebbledem::crushtest
