#include "stats/special_functions.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace pebbledem::stats {
namespace {
constexpr double kEpsilon = 1e-15;
constexpr int kMaxIterations = 10000;

// P(a, x) by its power series; converges fast for x < a + 1.
double lower_gamma_series(double a, double x, double log_prefactor) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < kMaxIterations; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * kEpsilon) break;
  }
  return sum * std::exp(log_prefactor);
}

// Q(a, x) = 1 - P(a, x) by the modified Lentz continued fraction; converges fast for x > a + 1.
double upper_gamma_fraction(double a, double x, double log_prefactor) {
  constexpr double tiny = std::numeric_limits<double>::min() / kEpsilon;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < kMaxIterations; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < kEpsilon) break;
  }
  return std::exp(log_prefactor) * h;
}
}  // namespace

double regularized_lower_gamma(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0)) throw std::invalid_argument("regularized_lower_gamma: needs a > 0 and x >= 0");
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return 1.0;
  const double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) return lower_gamma_series(a, x, log_prefactor);
  return 1.0 - upper_gamma_fraction(a, x, log_prefactor);
}

}  // namespace pebbledem::stats
