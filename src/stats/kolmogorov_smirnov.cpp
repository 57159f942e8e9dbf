#include "stats/kolmogorov_smirnov.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace pebbledem::stats {
namespace {

// Matrices of the Marsaglia-Tsang-Wang algorithm, with a separate power-of-ten exponent so that
// H^n neither overflows nor underflows.
struct ScaledMatrix {
  int m = 0;
  std::vector<double> a;
  int exponent10 = 0;
};

ScaledMatrix multiply(const ScaledMatrix& x, const ScaledMatrix& y) {
  ScaledMatrix z{x.m, std::vector<double>(x.a.size(), 0.0), x.exponent10 + y.exponent10};
  const int m = x.m;
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < m; ++k) {
      const double xik = x.a[i * m + k];
      if (xik == 0.0) continue;
      for (int j = 0; j < m; ++j) z.a[i * m + j] += xik * y.a[k * m + j];
    }
  return z;
}

void rescale(ScaledMatrix& x) {
  const int m = x.m;
  if (x.a[(m / 2) * m + m / 2] > 1e140) {
    for (double& v : x.a) v *= 1e-140;
    x.exponent10 += 140;
  }
}

ScaledMatrix power(const ScaledMatrix& h, int n) {
  if (n == 1) return h;
  ScaledMatrix half = power(h, n / 2);
  ScaledMatrix result = multiply(half, half);
  rescale(result);
  if (n % 2 == 1) {
    result = multiply(h, result);
    rescale(result);
  }
  return result;
}

double exact_kolmogorov_cdf(int n, double d) {
  const int k = static_cast<int>(n * d) + 1;
  const int m = 2 * k - 1;
  const double h = k - n * d;
  ScaledMatrix H{m, std::vector<double>(static_cast<std::size_t>(m) * m, 0.0), 0};
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) H.a[i * m + j] = (i - j + 1 < 0) ? 0.0 : 1.0;
  for (int i = 0; i < m; ++i) {
    H.a[i * m] -= std::pow(h, i + 1);
    H.a[(m - 1) * m + i] -= std::pow(h, m - i);
  }
  H.a[(m - 1) * m] += (2 * h - 1 > 0 ? std::pow(2 * h - 1, m) : 0.0);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      if (i - j + 1 > 0)
        for (int g = 1; g <= i - j + 1; ++g) H.a[i * m + j] /= g;
  ScaledMatrix Q = power(H, n);
  double s = Q.a[(k - 1) * m + k - 1];
  int exponent10 = Q.exponent10;
  for (int i = 1; i <= n; ++i) {
    s = s * i / n;
    if (s < 1e-140) {
      s *= 1e140;
      exponent10 -= 140;
    }
  }
  return s * std::pow(10.0, exponent10);
}

}  // namespace

double kolmogorov_limit_survival(double x) {
  if (x <= 0.0) return 1.0;
  if (x < 0.3) {
    // The alternating series converges slowly here; use the Jacobi-theta form of P(K <= x),
    // sqrt(2 pi)/x sum_k exp(-(2k-1)^2 pi^2 / (8 x^2)), which converges fast for small x.
    double sum = 0.0;
    for (int k = 1; k < 20; ++k) {
      const double t = (2.0 * k - 1.0) * std::numbers::pi;
      sum += std::exp(-t * t / (8.0 * x * x));
    }
    return 1.0 - std::sqrt(2.0 * std::numbers::pi) / x * sum;
  }
  double sum = 0.0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * x * x);
    sum += (k % 2 == 1 ? term : -term);
    if (term < 1e-17) break;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}

double kolmogorov_cdf(int n, double d) {
  if (n < 1) throw std::invalid_argument("kolmogorov_cdf: n must be at least 1");
  if (d <= 0.5 / n) return 0.0;  // D_n >= 1/(2n) always
  if (d >= 1.0) return 1.0;
  if (n > 2000) {
    const double root_n = std::sqrt(static_cast<double>(n));
    return 1.0 - kolmogorov_limit_survival((root_n + 0.12 + 0.11 / root_n) * d);
  }
  return std::clamp(exact_kolmogorov_cdf(n, d), 0.0, 1.0);
}

double ks_statistic(std::span<const double> sample, const std::function<double(double)>& cdf) {
  if (sample.empty()) throw std::invalid_argument("KS statistic of an empty sample");
  std::vector<double> sorted(sample.begin(), sample.end());
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(sorted.size());
  double d = 0.0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double f = cdf(sorted[i]);
    d = std::max({d, static_cast<double>(i + 1) / n - f, f - static_cast<double>(i) / n});
  }
  return d;
}

KsResult ks_test(std::span<const double> sample, const std::function<double(double)>& cdf) {
  const double d = ks_statistic(sample, cdf);
  return {d, std::clamp(1.0 - kolmogorov_cdf(static_cast<int>(sample.size()), d), 0.0, 1.0)};
}

}  // namespace pebbledem::stats
