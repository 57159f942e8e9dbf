#pragma once
// Viscous damping from a coefficient of restitution, in the form of LIGGGHTS's `hertz` normal and
// `tangential history` models (src/normal_model_hertz.h, tangential_model_history.h):
//   beta = ln e / sqrt(ln^2 e + pi^2)   (negative),
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  S_n = 2 E* sqrt(R* delta),
//   gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*),  S_t = 8 G* sqrt(R* delta).
// With the attractive part of the damped force allowed (no force limiting), the realised
// restitution of a binary collision equals e at every impact velocity.
#include <cmath>
#include <numbers>

namespace pebbledem::physics {

inline double restitution_beta(double restitution) {
  const double log_e = std::log(restitution);
  return log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
}

// The factor -2 sqrt(5/6) beta (>= 0) that multiplies sqrt(S m*) in both damping coefficients.
inline double damping_factor(double restitution) {
  return restitution >= 1.0 ? 0.0 : -2.0 * std::sqrt(5.0 / 6.0) * restitution_beta(restitution);
}

}  // namespace pebbledem::physics
