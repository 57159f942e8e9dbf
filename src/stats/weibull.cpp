#include "stats/weibull.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "stats/special_functions.h"

namespace pebbledem::stats {

double Weibull::pdf(double x) const {
  if (x < 0.0) return 0.0;
  if (x == 0.0) return shape < 1.0 ? INFINITY : (shape == 1.0 ? 1.0 / scale : 0.0);
  const double z = x / scale;
  return shape / scale * std::pow(z, shape - 1.0) * std::exp(-std::pow(z, shape));
}

double Weibull::cdf(double x) const { return x <= 0.0 ? 0.0 : -std::expm1(-std::pow(x / scale, shape)); }

double Weibull::quantile(double probability) const {
  if (!(probability >= 0.0 && probability <= 1.0)) throw std::invalid_argument("Weibull quantile: probability outside [0, 1]");
  if (probability == 1.0) return INFINITY;
  return scale * std::pow(-std::log1p(-probability), 1.0 / shape);
}

double Weibull::mean() const { return scale * std::tgamma(1.0 + 1.0 / shape); }

double Weibull::sd() const {
  const double g1 = std::tgamma(1.0 + 1.0 / shape), g2 = std::tgamma(1.0 + 2.0 / shape);
  return scale * std::sqrt(std::max(0.0, g2 - g1 * g1));
}

double Weibull::conditional_mean(double p_low, double p_high) const {
  if (!(p_low >= 0.0 && p_low < p_high && p_high <= 1.0))
    throw std::invalid_argument("Weibull conditional_mean: needs 0 <= p_low < p_high <= 1");
  // With t = (x/lambda)^k, the partial first moment is int_0^x u f(u) du = lambda Gamma(a) P(a, t),
  // a = 1 + 1/k, so the class mean is that difference divided by the class probability.
  const double a = 1.0 + 1.0 / shape;
  const auto t_of = [](double p) { return p >= 1.0 ? INFINITY : -std::log1p(-p); };
  const double partial = regularized_lower_gamma(a, t_of(p_high)) - regularized_lower_gamma(a, t_of(p_low));
  return scale * std::tgamma(a) * partial / (p_high - p_low);
}

double Weibull::sample(RandomStream& random) const { return quantile(random.uniform()); }

WeibullFit fit_weibull_mle(std::span<const double> values) {
  if (values.size() < 2) throw std::invalid_argument("Weibull fit needs at least two values");
  double largest = 0.0;
  for (double v : values) {
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument("Weibull fit needs positive, finite values");
    largest = std::max(largest, v);
  }
  // The likelihood equation for k is scale-free, so work with y = x / max(x) in (0, 1]: y^k never
  // overflows, whatever the unit of x.
  std::vector<double> log_y;
  log_y.reserve(values.size());
  for (double v : values) log_y.push_back(std::log(v / largest));
  const double n = static_cast<double>(values.size());
  double mean_log = 0.0;
  for (double l : log_y) mean_log += l;
  mean_log /= n;
  if (std::all_of(log_y.begin(), log_y.end(), [&](double l) { return std::fabs(l - log_y.front()) < 1e-14; }))
    throw std::invalid_argument("Weibull fit needs values that are not all equal");

  // g(k) = S1/S0 - 1/k - mean_log with S_j = sum y^k (ln y)^j; g'(k) = S2/S0 - (S1/S0)^2 + 1/k^2 > 0.
  const auto evaluate = [&](double k, double& g, double& dg) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (double l : log_y) {
      const double w = std::exp(k * l);
      s0 += w;
      s1 += w * l;
      s2 += w * l * l;
    }
    const double r = s1 / s0;
    g = r - 1.0 / k - mean_log;
    dg = s2 / s0 - r * r + 1.0 / (k * k);
  };
  // Start from the moment estimate k ~ pi / (sqrt(6) sd(ln x)); the root lies in [1e-3, 1e3] for
  // any sample a crush test can produce.
  double variance_log = 0.0;
  for (double l : log_y) variance_log += (l - mean_log) * (l - mean_log);
  variance_log /= n - 1.0;
  double low = 1e-3, high = 1e3;
  double k = std::clamp(std::numbers::pi / (std::sqrt(6.0 * variance_log)), 2e-3, 5e2);
  int iteration = 0;
  for (; iteration < 200; ++iteration) {
    double g = 0.0, dg = 0.0;
    evaluate(k, g, dg);
    if (g == 0.0) break;
    if (g > 0.0) high = k; else low = k;
    double next = k - g / dg;
    if (!(next >= low && next <= high)) next = 0.5 * (low + high);  // Newton left the bracket: bisect
    const bool converged = std::fabs(next - k) <= 1e-13 * k;
    k = next;
    if (converged) break;
  }
  double mean_power = 0.0;
  for (double l : log_y) mean_power += std::exp(k * l);
  mean_power /= n;
  const double scale = largest * std::pow(mean_power, 1.0 / k);
  const double root_n = std::sqrt(n);
  const double shape_se = k * std::sqrt(6.0) / std::numbers::pi / root_n;
  const double euler_gamma = std::numbers::egamma;
  const double scale_se = scale / (k * root_n) * std::sqrt(1.0 + 6.0 * (1.0 - euler_gamma) * (1.0 - euler_gamma) / (std::numbers::pi * std::numbers::pi));
  return {{k, scale}, shape_se, scale_se, iteration + 1};
}

}  // namespace pebbledem::stats
