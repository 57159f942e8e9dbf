#pragma once
// Hertz theory of two elastic spheres in contact: small pure functions on one contact, in SI units.
// Paper (Van Lew et al. 2015) Eq. 1-2; derivations in docs/physics.md.
#include <cmath>

namespace pebbledem::physics {

// 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j.
inline double effective_modulus(double E_i, double nu_i, double E_j, double nu_j) {
  return 1.0 / ((1.0 - nu_i * nu_i) / E_i + (1.0 - nu_j * nu_j) / E_j);
}

// 1/G* = 2(2 - nu_i)(1 + nu_i)/E_i + 2(2 - nu_j)(1 + nu_j)/E_j  (Mindlin; as LIGGGHTS).
inline double effective_shear_modulus(double E_i, double nu_i, double E_j, double nu_j) {
  return 1.0 / (2.0 * (2.0 - nu_i) * (1.0 + nu_i) / E_i + 2.0 * (2.0 - nu_j) * (1.0 + nu_j) / E_j);
}

// 1/R* = 1/R_i + 1/R_j; a flat wall is R_j -> infinity, so R* = R_i.
inline double effective_radius(double R_i, double R_j) { return R_i * R_j / (R_i + R_j); }

// Eq. 1: F = (4/3) E* sqrt(R*) delta^(3/2).
inline double hertz_force(double E_star, double R_star, double overlap) {
  return overlap > 0.0 ? (4.0 / 3.0) * E_star * std::sqrt(R_star * overlap) * overlap : 0.0;
}

// Eq. 2: a pebble of diameter d between two flat anvils, anvil travel s = 2 delta, R* = d/2 at each
// contact: F = (1/3) E* sqrt(d s^3), with E* the pebble-anvil effective modulus.
inline double platen_crush_force(double E_star_pebble_anvil, double diameter, double travel) {
  return travel > 0.0 ? (1.0 / 3.0) * E_star_pebble_anvil * std::sqrt(diameter * travel) * travel : 0.0;
}

// Eq. 4-5: the elastic energy stored in one Hertz contact up to overlap delta:
// W = (8/15) E* sqrt(R*) delta^(5/2).
inline double hertz_strain_energy(double E_star, double R_star, double overlap) {
  return overlap > 0.0 ? (8.0 / 15.0) * E_star * std::sqrt(R_star) * std::pow(overlap, 2.5) : 0.0;
}

// Inverts E* for a pebble of modulus E_p against an anvil (E_a, nu_a): given the fitted E*,
// E_p = (1 - nu_p^2) / (1/E* - (1 - nu_a^2)/E_a). Returns +inf if E* is at or above the anvil's
// limit (a pebble infinitely stiff), NaN for non-positive E*.
inline double pebble_modulus_from_effective(double E_star, double nu_p, double E_a, double nu_a) {
  if (!(E_star > 0.0)) return std::nan("");
  const double compliance = 1.0 / E_star - (1.0 - nu_a * nu_a) / E_a;
  return compliance > 0.0 ? (1.0 - nu_p * nu_p) / compliance : INFINITY;
}

}  // namespace pebbledem::physics
