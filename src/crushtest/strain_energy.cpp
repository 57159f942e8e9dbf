#include "crushtest/strain_energy.h"

#include <cmath>

namespace pebbledem::crushtest {

double strain_energy_to_crush(const CrushCurve& curve, double contact_offset_m, std::size_t crush) {
  const auto& s = curve.travel_m;
  const auto& f = curve.force_N;
  // The contact part: samples after the last one at or before s0.
  std::size_t first = 0;
  for (std::size_t i = crush + 1; i-- > 0;)
    if (s[i] <= contact_offset_m) {
      first = i + 1;
      break;
    }
  if (first > crush) return 0.0;
  double energy = 0.0;
  if (first > 0) energy += 0.5 * f[first] * (s[first] - contact_offset_m);
  for (std::size_t i = first + 1; i <= crush; ++i) energy += 0.5 * (f[i] + f[i - 1]) * (s[i] - s[i - 1]);
  return energy;
}

double hertz_energy_below(double force_N, double prefactor) {
  if (!(force_N > 0.0) || !(prefactor > 0.0)) return 0.0;
  return 0.4 * force_N * std::pow(force_N / prefactor, 2.0 / 3.0);
}

}  // namespace pebbledem::crushtest
