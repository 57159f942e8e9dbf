#include "crushtest/hertz_fit.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "common/error.h"

namespace pebbledem::crushtest {
namespace {

// Samples of the window in scaled units: t = (s - s_crush) / L, y = F / F_crush, so that the search
// runs on numbers of order one whatever the units and sizes.
struct ScaledWindow {
  std::vector<double> t, y;
  double travel_scale = 1.0, force_scale = 1.0, crush_travel = 0.0;
};

ScaledWindow scale_window(const CrushCurve& curve, const CurveLandmarks& marks, const FitWindow& w) {
  ScaledWindow sw;
  sw.crush_travel = curve.travel_m[marks.crush];
  sw.travel_scale = sw.crush_travel - curve.travel_m[marks.load_start];
  sw.force_scale = curve.force_N[marks.crush];
  if (!(sw.travel_scale > 0.0))
    throw InputError(fmt::format("{}: pebble '{}': the travel does not increase from the start of the load (line {}) to the crush (line {})",
                                 curve.source, curve.pebble, curve.line[marks.load_start], curve.line[marks.crush]));
  for (std::size_t i = w.first; i <= w.last; ++i) {
    sw.t.push_back((curve.travel_m[i] - sw.crush_travel) / sw.travel_scale);
    sw.y.push_back(curve.force_N[i] / sw.force_scale);
  }
  return sw;
}

struct Residual {
  double ssr;
  double prefactor;  // best A for this t0, scaled units
};

// For fixed t0: A = sum(y g) / sum(g^2) with g = (t - t0)^(3/2); SSR = sum y^2 - A sum(y g).
Residual residual_at(const ScaledWindow& sw, double t0) {
  double syy = 0.0, syg = 0.0, sgg = 0.0;
  for (std::size_t i = 0; i < sw.t.size(); ++i) {
    const double y = sw.y[i];
    syy += y * y;
    const double u = sw.t[i] - t0;
    if (u > 0.0) {
      const double g = u * std::sqrt(u);
      syg += y * g;
      sgg += g * g;
    }
  }
  if (!(sgg > 0.0) || syg <= 0.0) return {syy, 0.0};  // A >= 0: a pebble cannot pull
  return {std::max(0.0, syy - syg * syg / sgg), syg / sgg};
}

}  // namespace

FitWindow fit_window(const CurveLandmarks& marks) {
  const std::size_t loaded = marks.crush - marks.load_start;
  const std::size_t margin = loaded / 2;
  return {marks.load_start > margin ? marks.load_start - margin : 0, marks.crush};
}

double power_law_r2(const CrushCurve& curve, const FitWindow& window, double s0, double A, double n) {
  double mean = 0.0;
  for (std::size_t i = window.first; i <= window.last; ++i) mean += curve.force_N[i];
  mean /= static_cast<double>(window.last - window.first + 1);
  double ssr = 0.0, sst = 0.0;
  for (std::size_t i = window.first; i <= window.last; ++i) {
    const double u = curve.travel_m[i] - s0;
    const double model = u > 0.0 ? A * std::pow(u, n) : 0.0;
    ssr += (curve.force_N[i] - model) * (curve.force_N[i] - model);
    sst += (curve.force_N[i] - mean) * (curve.force_N[i] - mean);
  }
  return sst > 0.0 ? 1.0 - ssr / sst : 0.0;
}

HertzFit fit_hertz_least_squares(const CrushCurve& curve, const CurveLandmarks& marks) {
  HertzFit fit;
  fit.window = fit_window(marks);
  const ScaledWindow sw = scale_window(curve, marks, fit.window);

  // Initial contact: the Hertz curve through the load-start sample and the crush point,
  // (F_ls/F_c)^(2/3) = (s_ls - s0)/(s_c - s0). In scaled units s_ls is -1 and s_c is 0.
  const double y_start = std::max(0.0, curve.force_N[marks.load_start] / sw.force_scale);
  const double r = std::pow(std::min(y_start, 0.9), 2.0 / 3.0);
  const double t_guess = -1.0 / (1.0 - r);
  const double u_guess = -t_guess;

  // Upper bound: leave at least five samples in contact.
  std::vector<double> sorted_t = sw.t;
  std::sort(sorted_t.begin(), sorted_t.end());
  const double t_high = std::min(t_guess + 0.6 * u_guess, sorted_t[sorted_t.size() - std::min<std::size_t>(5, sorted_t.size())]);
  double t_low = t_guess - u_guess;

  // Coarse scan (the residual need not be unimodal far from the optimum), widened downwards while
  // the best point sits on the lower edge: a long pre-load puts the contact well before the data.
  constexpr int kGrid = 64;
  double best_t = t_guess, best_ssr = INFINITY, step = 0.0;
  for (int widen = 0; widen < 8; ++widen) {
    step = (t_high - t_low) / kGrid;
    int best_j = 0;
    for (int j = 0; j <= kGrid; ++j) {
      const double t0 = t_low + j * step;
      const double ssr = residual_at(sw, t0).ssr;
      ++fit.evaluations;
      if (ssr < best_ssr) {
        best_ssr = ssr;
        best_t = t0;
        best_j = j;
      }
    }
    if (best_j > 0) break;
    t_low -= 2.0 * (t_high - t_low);
  }

  // Golden-section refinement in the grid cell pair around the best point.
  constexpr double kInvPhi = 0.6180339887498949;
  double a = best_t - step, b = std::min(best_t + step, t_high);
  double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
  double fc = residual_at(sw, c).ssr, fd = residual_at(sw, d).ssr;
  fit.evaluations += 2;
  while (b - a > 1e-9) {
    if (fc < fd) {
      b = d; d = c; fd = fc;
      c = b - kInvPhi * (b - a);
      fc = residual_at(sw, c).ssr;
    } else {
      a = c; c = d; fc = fd;
      d = a + kInvPhi * (b - a);
      fd = residual_at(sw, d).ssr;
    }
    ++fit.evaluations;
  }
  double t0 = 0.5 * (a + b);
  if (residual_at(sw, t0).ssr > best_ssr) t0 = best_t;
  const Residual best = residual_at(sw, t0);

  fit.contact_offset_m = sw.crush_travel + t0 * sw.travel_scale;
  // Back to SI: F = A_scaled F_c ((s - s0)/L)^(3/2).
  fit.prefactor = best.prefactor * sw.force_scale / std::pow(sw.travel_scale, 1.5);
  fit.E_star_Pa = 3.0 * fit.prefactor / std::sqrt(curve.diameter_m);
  fit.r2 = power_law_r2(curve, fit.window, fit.contact_offset_m, fit.prefactor, 1.5);
  return fit;
}

}  // namespace pebbledem::crushtest
