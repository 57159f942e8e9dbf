#include "crushtest/power_law_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace pebbledem::crushtest {
namespace {

constexpr double kMinExponent = 0.5, kMaxExponent = 5.0;

// Parameters in scaled units (t = (s - s_c)/L, y = F/F_c): b, n, t0.
using Params = std::array<double, 3>;

double sum_of_squares(const std::vector<double>& t, const std::vector<double>& y, const Params& p) {
  double ssr = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double u = t[i] - p[2];
    const double model = u > 0.0 ? p[0] * std::pow(u, p[1]) : 0.0;
    ssr += (y[i] - model) * (y[i] - model);
  }
  return ssr;
}

// Solves the 3x3 system M x = r by Gaussian elimination with partial pivoting.
bool solve3(std::array<std::array<double, 3>, 3> m, std::array<double, 3> r, std::array<double, 3>& x) {
  for (int col = 0; col < 3; ++col) {
    int pivot = col;
    for (int row = col + 1; row < 3; ++row)
      if (std::fabs(m[row][col]) > std::fabs(m[pivot][col])) pivot = row;
    if (!(std::fabs(m[pivot][col]) > 1e-300)) return false;
    std::swap(m[col], m[pivot]);
    std::swap(r[col], r[pivot]);
    for (int row = col + 1; row < 3; ++row) {
      const double factor = m[row][col] / m[col][col];
      for (int k = col; k < 3; ++k) m[row][k] -= factor * m[col][k];
      r[row] -= factor * r[col];
    }
  }
  for (int row = 2; row >= 0; --row) {
    double v = r[row];
    for (int k = row + 1; k < 3; ++k) v -= m[row][k] * x[k];
    x[row] = v / m[row][row];
  }
  return true;
}

}  // namespace

PowerLawFit fit_power_law(const CrushCurve& curve, const HertzFit& hertz) {
  const FitWindow& w = hertz.window;
  const double s_c = curve.travel_m[w.last];
  const double f_c = curve.force_N[w.last];
  const double length = std::max(s_c - hertz.contact_offset_m, 1e-30);
  std::vector<double> t, y;
  for (std::size_t i = w.first; i <= w.last; ++i) {
    t.push_back((curve.travel_m[i] - s_c) / length);
    y.push_back(curve.force_N[i] / f_c);
  }
  // Hertz start: n = 3/2 and the Hertz contact (t0 = -1 by the choice of L).
  Params p{hertz.prefactor * std::pow(length, 1.5) / f_c, 1.5, -1.0};
  double ssr = sum_of_squares(t, y, p);
  double lambda = 1e-3;
  PowerLawFit fit;
  for (int iteration = 0; iteration < 200; ++iteration) {
    // Normal equations J^T J dp = J^T r with the Marquardt scaling of the diagonal.
    std::array<std::array<double, 3>, 3> jtj{};
    std::array<double, 3> jtr{};
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double u = t[i] - p[2];
      if (u <= 0.0) continue;
      const double un = std::pow(u, p[1]);
      const double model = p[0] * un;
      const std::array<double, 3> j{un, model * std::log(u), -p[0] * p[1] * un / u};
      const double residual = y[i] - model;
      for (int a = 0; a < 3; ++a) {
        jtr[a] += j[a] * residual;
        for (int b = 0; b < 3; ++b) jtj[a][b] += j[a] * j[b];
      }
    }
    bool improved = false;
    for (int attempt = 0; attempt < 30 && !improved; ++attempt) {
      auto m = jtj;
      for (int a = 0; a < 3; ++a) m[a][a] *= 1.0 + lambda;
      std::array<double, 3> step{};
      if (!solve3(m, jtr, step)) {
        lambda *= 10.0;
        continue;
      }
      Params trial{p[0] + step[0], std::clamp(p[1] + step[1], kMinExponent, kMaxExponent), p[2] + step[2]};
      trial[2] = std::min(trial[2], t.back() - 1e-6);  // keep the crush point in contact
      const double trial_ssr = (trial[0] > 0.0) ? sum_of_squares(t, y, trial) : INFINITY;
      if (trial_ssr < ssr) {
        const double change = ssr - trial_ssr;
        p = trial;
        ssr = trial_ssr;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (change <= 1e-12 * ssr + 1e-300) fit.converged = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) fit.converged = true;  // no downhill step left: a minimum within tolerance
    if (fit.converged) break;
  }
  fit.exponent = p[1];
  fit.contact_offset_m = s_c + p[2] * length;
  fit.prefactor = p[0] * f_c / std::pow(length, p[1]);
  fit.r2 = power_law_r2(curve, w, fit.contact_offset_m, fit.prefactor, fit.exponent);
  return fit;
}

}  // namespace pebbledem::crushtest
