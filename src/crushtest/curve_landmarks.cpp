#include "crushtest/curve_landmarks.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "common/error.h"

namespace pebbledem::crushtest {
namespace {

double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Noise from the second differences of the first samples: they cancel a linear trend (the slow
// rise of a pre-loaded record), and their median absolute value is blind to a few outliers. For
// white noise of sd sigma, x[i+1] - 2 x[i] + x[i-1] has sd sqrt(6) sigma.
double estimate_noise(const std::vector<double>& force) {
  const std::size_t m = std::min(force.size(), std::clamp<std::size_t>(force.size() / 20, 8, 60));
  std::vector<double> curvature;
  for (std::size_t i = 1; i + 1 < m; ++i) curvature.push_back(std::fabs(force[i + 1] - 2.0 * force[i] + force[i - 1]));
  if (curvature.empty()) return 0.0;
  return 1.4826 * median_of(curvature) / std::sqrt(6.0);
}

}  // namespace

CurveLandmarks find_landmarks(const CrushCurve& curve, const LandmarkOptions& options) {
  const auto& force = curve.force_N;
  const std::size_t n = force.size();
  if (n < options.min_points)
    throw InputError(fmt::format("{}: pebble '{}': only {} samples, at least {} needed", curve.source, curve.pebble, n, options.min_points));

  CurveLandmarks marks;
  double largest = 0.0;
  for (double f : force) largest = std::max(largest, std::fabs(f));
  // A floor keeps a perfectly noiseless (synthetic) curve from having a zero threshold.
  marks.noise_N = std::max(estimate_noise(force), 1e-9 * largest);

  // Crush: the running maximum until the first sample below drop_fraction of it. Drops are only
  // looked for once the maximum is clear of the noise and has reached a tenth of the record's
  // maximum, so neither run-in noise nor a wobble of a few mN at first touch can end the curve
  // (rubble never recompacts to ten times the crush force).
  const double clear = options.clear_of_noise_sd * marks.noise_N;
  const double significant = std::max(clear, options.significant_fraction * *std::max_element(force.begin(), force.end()));
  std::size_t peak = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (force[i] > force[peak]) peak = i;
    if (force[peak] >= significant && force[i] < options.drop_fraction * force[peak]) {
      marks.drop_recorded = true;
      break;
    }
  }
  marks.crush = peak;
  const double crush_force = force[peak];
  if (!(crush_force > clear))
    throw InputError(fmt::format("{}: pebble '{}': the force never rises clear of the noise (peak {:.4g} N at line {}, noise sd {:.3g} N; "
                                 "needs {:g} sd)",
                                 curve.source, curve.pebble, crush_force, curve.line.empty() ? 0 : curve.line[peak], marks.noise_N,
                                 options.clear_of_noise_sd));

  // Load start: after the last sample before the crush that is not clear of zero force. A curve
  // recorded under a pre-load has none, and is loaded from its first sample.
  marks.load_threshold_N = std::max(options.load_threshold_sd * marks.noise_N, 0.005 * crush_force);
  marks.load_start = 0;
  marks.loaded_from_start = true;
  for (std::size_t i = peak; i-- > 0;)
    if (force[i] <= marks.load_threshold_N) {
      marks.load_start = i + 1;
      marks.loaded_from_start = false;
      break;
    }
  const std::size_t loaded = marks.crush - marks.load_start + 1;
  if (loaded < options.min_points)
    throw InputError(fmt::format("{}: pebble '{}': only {} samples from the start of the load (line {}) to the crush (line {}), "
                                 "at least {} needed",
                                 curve.source, curve.pebble, loaded, curve.line.empty() ? 0 : curve.line[marks.load_start],
                                 curve.line.empty() ? 0 : curve.line[marks.crush], options.min_points));
  return marks;
}

}  // namespace pebbledem::crushtest
