#include "crushtest/kappa_scan.h"

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace pebbledem::crushtest {

std::array<double, 4> fit_cubic(const CrushCurve& curve, std::size_t first, std::size_t last) {
  const double s_first = curve.travel_m[first];
  const double span = curve.travel_m[last] - s_first;
  if (!(span > 0.0)) throw std::invalid_argument("fit_cubic: travel does not increase");
  // Normal equations on the scaled variable (well conditioned for a cubic on [0, 1]).
  std::array<std::array<double, 5>, 4> m{};
  for (std::size_t i = first; i <= last; ++i) {
    const double x = (curve.travel_m[i] - s_first) / span;
    const double powers[7] = {1, x, x * x, x * x * x, x * x * x * x, x * x * x * x * x, x * x * x * x * x * x};
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) m[a][b] += powers[a + b];
      m[a][4] += powers[a] * curve.force_N[i];
    }
  }
  for (int col = 0; col < 4; ++col) {
    int pivot = col;
    for (int row = col + 1; row < 4; ++row)
      if (std::fabs(m[row][col]) > std::fabs(m[pivot][col])) pivot = row;
    std::swap(m[col], m[pivot]);
    if (!(std::fabs(m[col][col]) > 1e-300)) throw std::invalid_argument("fit_cubic: singular (too few distinct travels)");
    for (int row = col + 1; row < 4; ++row) {
      const double factor = m[row][col] / m[col][col];
      for (int k = col; k < 5; ++k) m[row][k] -= factor * m[col][k];
    }
  }
  std::array<double, 4> c{};
  for (int row = 3; row >= 0; --row) {
    double v = m[row][4];
    for (int k = row + 1; k < 4; ++k) v -= m[row][k] * c[k];
    c[row] = v / m[row][row];
  }
  return c;
}

KappaScan scan_kappa(const CrushCurve& curve, const CurveLandmarks& marks,
                     const std::function<double(double)>& e_star_of_kappa, const KappaScanSettings& settings) {
  KappaScan scan;
  // The paper's method sees the curve from the start of the load (for a pre-loaded record, the
  // first sample) to the crush: the truncation at the maximum of k-finder.py. The start is moved up
  // to the first sample carrying start_fraction of the crush force: below that the cubic cannot
  // follow the Hertz curve's infinite curvature at contact, and its error at the start force would
  // shift the whole Hertz curve sideways (5 % in kappa on an exact curve starting at 0.5 %).
  std::size_t first = marks.load_start;
  const std::size_t last = marks.crush;
  while (first + 10 < last && curve.force_N[first] < settings.start_fraction * curve.force_N[last]) ++first;
  const auto c = fit_cubic(curve, first, last);
  const double s_start = curve.travel_m[first];
  const double span = curve.travel_m[last] - s_start;
  const int points = settings.evaluation_points;
  std::vector<double> x(static_cast<std::size_t>(points)), smooth(x.size());
  for (int i = 0; i < points; ++i) {
    x[i] = static_cast<double>(i) / (points - 1);
    smooth[i] = c[0] + x[i] * (c[1] + x[i] * (c[2] + x[i] * c[3]));
  }
  scan.start_force_N = std::max(0.0, smooth.front());  // the pre-load the Hertz curve is shifted by
  const double root_d = std::sqrt(curve.diameter_m);

  double best_error = INFINITY;
  for (int j = 1; j <= settings.steps; ++j) {
    const double kappa = static_cast<double>(j) / settings.steps;
    const double E_star = e_star_of_kappa(kappa);
    const double A = E_star * root_d / 3.0;
    // The Hertz curve shifted to carry the start force at s_start: its overlap there is delta0.
    const double delta0 = std::pow(scan.start_force_N / A, 2.0 / 3.0);
    double error = 0.0;
    for (int i = 0; i < points; ++i) {
      const double u = delta0 + x[i] * span;
      const double diff = A * u * std::sqrt(u) - smooth[i];
      error += diff * diff;
    }
    if (error < best_error) {
      best_error = error;
      scan.kappa = kappa;
      scan.E_star_Pa = E_star;
      scan.contact_offset_m = s_start - delta0;
    }
  }
  scan.at_upper_limit = scan.kappa >= 1.0 - 0.5 / settings.steps;
  // Judge the result on the raw samples, over the same window as the least-squares fit.
  scan.window = fit_window(marks);
  scan.r2 = power_law_r2(curve, scan.window, scan.contact_offset_m, scan.E_star_Pa * root_d / 3.0, 1.5);
  return scan;
}

}  // namespace pebbledem::crushtest
