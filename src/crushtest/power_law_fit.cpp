#include "crushtest/power_law_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace pebbledem::crushtest {
namespace {

constexpr double kMinExponent = 0.5, kMaxExponent = 5.0;
constexpr std::size_t kMaxFitSamples = 500;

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
  // A diagnostic needs no more than ~500 samples: longer records are thinned by a uniform stride
  // (the crush point always kept), which makes the fit 5x cheaper on 2,500-sample Zwick records
  // and changes n by far less than the flag's range. R^2 is still computed on every sample.
  const std::size_t stride = std::max<std::size_t>(1, (w.last - w.first + 1) / kMaxFitSamples);
  for (std::size_t i = w.last + 1; i-- > w.first;) {
    if ((w.last - i) % stride != 0) continue;
    t.push_back((curve.travel_m[i] - s_c) / length);
    y.push_back(curve.force_N[i] / f_c);
  }
  std::reverse(t.begin(), t.end());
  std::reverse(y.begin(), y.end());
  // Hertz start: n = 3/2 and the Hertz contact (t0 = -1 by the choice of L).
  Params p{hertz.prefactor * std::pow(length, 1.5) / f_c, 1.5, -1.0};
  double ssr = sum_of_squares(t, y, p);
  double lambda = 1e-3;
  int bound_steps = 0;
  PowerLawFit fit;
  // Levenberg-Marquardt: at most 100 Jacobians; a step is tried with growing damping until it
  // lowers the residual. Converged when an accepted step gains less than 1e-9 of the residual, or
  // when even a heavily damped step (lambda 1e8, a gradient step of negligible length) cannot.
  for (; fit.iterations < 100 && !fit.converged; ++fit.iterations) {
    std::array<std::array<double, 3>, 3> jtj{};
    std::array<double, 3> jtr{};
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double u = t[i] - p[2];
      if (u <= 0.0) continue;
      const double log_u = std::log(u);
      const double un = std::exp(p[1] * log_u);
      const double model = p[0] * un;
      const std::array<double, 3> j{un, model * log_u, -p[0] * p[1] * un / u};
      const double residual = y[i] - model;
      for (int a = 0; a < 3; ++a) {
        jtr[a] += j[a] * residual;
        for (int b = 0; b < 3; ++b) jtj[a][b] += j[a] * j[b];
      }
    }
    while (true) {
      if (lambda > 1e8) {
        fit.converged = true;
        break;
      }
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
        if (ssr - trial_ssr <= 1e-9 * ssr) fit.converged = true;
        // Pinned at an exponent bound: the curve is far from any power law of a plausible n; the
        // remaining crawl along the bound would not change the verdict.
        const bool pinned = (trial[1] == kMinExponent || trial[1] == kMaxExponent) && trial[1] == p[1];
        bound_steps = pinned ? bound_steps + 1 : 0;
        if (bound_steps >= 3) fit.converged = true;
        p = trial;
        ssr = trial_ssr;
        lambda = std::max(lambda / 10.0, 1e-12);
        break;
      }
      lambda *= 10.0;
    }
  }
  fit.exponent = p[1];
  fit.contact_offset_m = s_c + p[2] * length;
  fit.prefactor = p[0] * f_c / std::pow(length, p[1]);
  fit.r2 = power_law_r2(curve, w, fit.contact_offset_m, fit.prefactor, fit.exponent);
  return fit;
}

}  // namespace pebbledem::crushtest
