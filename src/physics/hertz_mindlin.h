#pragma once
// The Hertz-Mindlin contact law on one contact, as a small pure evaluator (HOOMD-blue style): the
// neighbour loops call it for pebble-pebble and pebble-wall contacts alike, and tests call it
// directly. Same formulas as LIGGGHTS `model hertz tangential history` (docs/physics.md):
//   normal:     F_n = k_n delta - gamma_n v_n,  k_n = (4/3) E* sqrt(R* delta)
//   tangential: xi <- xi - (xi.n) n + v_t dt (incremental spring, kept in the tangent plane),
//               F_t = -k_t xi - gamma_t v_t,   k_t = S_t = 8 G* sqrt(R* delta),
//               Coulomb cap: if k_t |xi| > mu |F_n|: F_t = -mu |F_n| xi/|xi|, xi = -F_t / k_t (no damping).
#include <cmath>

namespace pebbledem::physics {

struct ContactGeometry {
  double nx, ny, nz;  // unit normal, pointing from the other body to this pebble
  double overlap;     // delta > 0 [m]
  // Velocity of this pebble's contact point relative to the other body's [m/s]:
  // v_i - v_j + n x (r_i w_i + r_j w_j).
  double vx, vy, vz;
};

struct ContactPair {
  double E_star;       // [Pa]
  double G_star;       // [Pa]
  double R_star;       // [m]
  double sqrt_m_star;  // square root of the reduced mass m* [kg^1/2] (the damping needs only it)
};

struct ContactLaw {
  double friction;        // Coulomb coefficient mu
  double damping_factor;  // -2 sqrt(5/6) beta(e), see damping.h
  bool limit_force;       // clip the normal force at zero (no attraction from damping)
};

struct TangentialHistory {
  double x = 0, y = 0, z = 0;  // accumulated tangential displacement xi [m]
};

struct ContactForce {
  double normal;         // signed normal force on this pebble along n [N] (> 0 repulsive)
  double tx, ty, tz;     // tangential force on this pebble [N]
};

// Evaluates the contact and advances the tangential history by one step of length dt.
// Branch-free (both the sticking and the sliding force are computed and one is selected), so that
// the contact loops that inline it vectorise; the arithmetic of the selected branch is exactly
// that of the two-branch form, operation by operation, so results are unchanged.
inline ContactForce evaluate_hertz_mindlin(const ContactGeometry& g, const ContactPair& p, const ContactLaw& law,
                                           TangentialHistory& xi, double dt) {
  const double contact_radius = std::sqrt(p.R_star * g.overlap);  // a = sqrt(R* delta)
  const double S_n = 2.0 * p.E_star * contact_radius;
  const double k_n = (2.0 / 3.0) * S_n;
  const double S_t = 8.0 * p.G_star * contact_radius;
  const double damping_root = law.damping_factor * p.sqrt_m_star;

  const double v_n = g.vx * g.nx + g.vy * g.ny + g.vz * g.nz;
  const double damped = k_n * g.overlap - damping_root * std::sqrt(S_n) * v_n;
  const double normal = law.limit_force && damped < 0.0 ? 0.0 : damped;

  const double vtx = g.vx - v_n * g.nx, vty = g.vy - v_n * g.ny, vtz = g.vz - v_n * g.nz;
  // Keep the spring in the current tangent plane, then add this step's slip.
  const double xi_n = xi.x * g.nx + xi.y * g.ny + xi.z * g.nz;
  const double x1 = xi.x + (vtx * dt - xi_n * g.nx);
  const double y1 = xi.y + (vty * dt - xi_n * g.ny);
  const double z1 = xi.z + (vtz * dt - xi_n * g.nz);

  const double spring2 = S_t * S_t * (x1 * x1 + y1 * y1 + z1 * z1);
  const double coulomb = law.friction * std::fabs(normal);
  // Sliding: the spring force is capped at mu |F_n| and the spring shortened to match (no
  // damping). Sticking: spring plus tangential damping.
  const bool sliding = spring2 > coulomb * coulomb;
  const double scale = coulomb / std::sqrt(spring2);  // only used when sliding (spring2 > 0 then)
  const double gamma_t = damping_root * std::sqrt(S_t);
  xi.x = sliding ? x1 * scale : x1;
  xi.y = sliding ? y1 * scale : y1;
  xi.z = sliding ? z1 * scale : z1;
  ContactForce f{normal, 0, 0, 0};
  f.tx = sliding ? -S_t * xi.x : -S_t * xi.x - gamma_t * vtx;
  f.ty = sliding ? -S_t * xi.y : -S_t * xi.y - gamma_t * vty;
  f.tz = sliding ? -S_t * xi.z : -S_t * xi.z - gamma_t * vtz;
  return f;
}

// Rolling resistance, constant directional torque model (LIGGGHTS `rolling_friction cdt`):
// M = -mu_r R* |F_n| w_rel/|w_rel| with w_rel = w_i - w_j. Returns the torque on pebble i.
struct Torque {
  double x = 0, y = 0, z = 0;
};
inline Torque rolling_resistance_torque(double rolling_friction, double R_star, double normal_force, double wrx,
                                        double wry, double wrz) {
  const double w2 = wrx * wrx + wry * wry + wrz * wrz;
  if (rolling_friction <= 0.0 || w2 <= 0.0) return {};
  const double scale = -rolling_friction * R_star * std::fabs(normal_force) / std::sqrt(w2);
  return {scale * wrx, scale * wry, scale * wrz};
}

}  // namespace pebbledem::physics
