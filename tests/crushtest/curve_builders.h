#pragma once
// Small builders of crush curves for the tests: exact Hertz curves (Eq. 2) with optional noise,
// run-in, pre-load and post-crush data, in SI units.
#include <cmath>
#include <functional>
#include <string>

#include "crushtest/crush_curve.h"
#include "physics/hertz.h"
#include "stats/random_stream.h"

namespace pebbledem::crushtest::testing {

struct HertzCurveSpec {
  double diameter_m = 0.5e-3;
  double E_star_Pa = 45e9;
  double crush_travel_m = 8e-6;   // from the contact
  double contact_m = 3e-6;        // travel of the contact (negative: recorded under a pre-load)
  int points_to_crush = 400;
  int run_in_points = 150;        // samples before the contact (ignored when contact_m < 0)
  double noise_N = 0.0;
  std::uint64_t seed = 3;
};

inline double prefactor(const HertzCurveSpec& spec) { return spec.E_star_Pa * std::sqrt(spec.diameter_m) / 3.0; }

// Samples on a uniform travel grid from the first run-in point (or from travel 0 under a pre-load)
// to the crush point, which is the last sample.
inline CrushCurve hertz_curve(const HertzCurveSpec& spec, const std::function<double(double)>& shape = {}) {
  CrushCurve c;
  c.pebble = "test";
  c.source = "test.csv";
  c.diameter_m = spec.diameter_m;
  stats::RandomStream random(spec.seed);
  const double du = spec.crush_travel_m / spec.points_to_crush;
  const double A = prefactor(spec);
  const auto force = [&](double u) { return shape ? shape(u) : A * std::pow(std::max(0.0, u), 1.5); };
  std::size_t line = 2;
  const auto add = [&](double s, double f) {
    c.travel_m.push_back(s);
    c.force_N.push_back(f + (spec.noise_N > 0 ? random.normal(0.0, spec.noise_N) : 0.0));
    c.line.push_back(line++);
  };
  if (spec.contact_m >= 0) {
    for (int i = spec.run_in_points; i > 0; --i) add(spec.contact_m - i * du, 0.0);
    for (int i = 0; i <= spec.points_to_crush; ++i) add(spec.contact_m + i * du, force(i * du));
  } else {
    for (double s = 0.0; s <= spec.contact_m + spec.crush_travel_m + 1e-15; s += du) add(s, force(s - spec.contact_m));
  }
  return c;
}

// Appends samples after the crush: a drop to `level` times the peak, then rubble rising to `final`.
inline void append_rubble(CrushCurve& c, double level, double final, int points) {
  const double peak = c.force_N.back(), s = c.travel_m.back();
  const double ds = c.travel_m[c.size() - 1] - c.travel_m[c.size() - 2];
  for (int i = 1; i <= points; ++i) {
    const double x = static_cast<double>(i) / points;
    c.travel_m.push_back(s + i * ds);
    c.force_N.push_back(peak * (level + (final - level) * x * x));
    c.line.push_back(c.line.back() + 1);
  }
}

}  // namespace pebbledem::crushtest::testing
