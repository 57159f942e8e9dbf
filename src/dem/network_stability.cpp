#include "dem/network_stability.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace pebbledem::dem {

double leapfrog_critical_timestep(double omega, double c) {
  // Positive root of omega^2 dt^2 + 2 c dt - 4 = 0, written without cancellation.
  if (omega <= 0.0 && c <= 0.0) return std::numeric_limits<double>::infinity();
  if (omega <= 0.0) return 2.0 / c;
  return 4.0 / (c + std::sqrt(c * c + 4.0 * omega * omega));
}

namespace {

// One touching contact, linearised: the generalised indices of its two bodies (the second is -1
// for a wall), the unit normal from the second body to the first, the lever arms to the contact
// point, and the normal and tangential coefficients of the operator being iterated (stiffness or
// damping).
struct LinearContact {
  std::int64_t i, j;
  double nx, ny, nz;
  double arm_i, arm_j;
  double stiffness_n, stiffness_t;  // S_n, S_t [N/m]
  double damping_n, damping_t;      // gamma_n, gamma_t [N s/m]
};

struct Vec {
  double x, y, z;
};
inline Vec cross(const Vec& a, const Vec& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

std::vector<LinearContact> linearise(const ParticleStore& s, const PairContacts& pairs, const WallContacts& wc,
                                     const std::vector<PlaneWall>& walls, const ForceSettings& settings) {
  std::vector<LinearContact> out;
  out.reserve(pairs.size() + wc.size());
  const double D = settings.damping_factor;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double delta = pairs.overlap[k];
    if (!(delta > 0.0)) continue;
    const std::size_t i = pairs.first[k], j = pairs.second[k];
    const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (!(d > 0.0)) continue;
    const double R_star = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
    const double E_star = 1.0 / (s.elastic_compliance[i] + s.elastic_compliance[j]);
    const double G_star = 1.0 / (s.shear_compliance[i] + s.shear_compliance[j]);
    const double m_star = s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j]);
    const double a = std::sqrt(R_star * delta);
    const double S_n = 2.0 * E_star * a, S_t = 8.0 * G_star * a;
    out.push_back({static_cast<std::int64_t>(s.owner[i]), static_cast<std::int64_t>(s.owner[j]), dx / d, dy / d, dz / d,
                   s.radius[i] - 0.5 * delta, s.radius[j] - 0.5 * delta, S_n, S_t, D * std::sqrt(m_star * S_n),
                   D * std::sqrt(m_star * S_t)});
  }
  for (std::size_t k = 0; k < wc.size(); ++k) {
    const double delta = wc.overlap[k];
    if (!(delta > 0.0)) continue;
    const std::size_t i = wc.pebble[k];
    const PlaneWall& w = walls[wc.wall[k]];
    if (!w.active) continue;
    const double E_star = 1.0 / (s.elastic_compliance[i] + w.elastic_compliance());
    const double G_star = 1.0 / (s.shear_compliance[i] + w.shear_compliance());
    const double a = std::sqrt(s.radius[i] * delta);
    const double S_n = 2.0 * E_star * a, S_t = 8.0 * G_star * a;
    out.push_back({static_cast<std::int64_t>(s.owner[i]), -1, w.normal.x, w.normal.y, w.normal.z, s.radius[i] - 0.5 * delta, 0.0,
                   S_n, S_t, D * std::sqrt(s.mass[i] * S_n), D * std::sqrt(s.mass[i] * S_t)});
  }
  return out;
}

// y = M^-1/2 A M^-1/2 w over 6 values per owned pebble (translation, then rotation), where A is
// the stiffness (use_damping false) or the damping operator: A = sum over contacts of B^T S B,
// B mapping the bodies' motions to the relative motion of the contact points,
// u = (t_i - t_j) + n x (arm_i theta_i + arm_j theta_j).
void apply(const std::vector<LinearContact>& contacts, const std::vector<double>& inv_sqrt_mass,
           const std::vector<double>& inv_sqrt_inertia, bool use_damping, const std::vector<double>& w, std::vector<double>& y) {
  std::fill(y.begin(), y.end(), 0.0);
  auto trans = [&](std::int64_t b) { return Vec{w[6 * b] * inv_sqrt_mass[b], w[6 * b + 1] * inv_sqrt_mass[b], w[6 * b + 2] * inv_sqrt_mass[b]}; };
  auto rot = [&](std::int64_t b) {
    return Vec{w[6 * b + 3] * inv_sqrt_inertia[b], w[6 * b + 4] * inv_sqrt_inertia[b], w[6 * b + 5] * inv_sqrt_inertia[b]};
  };
  for (const LinearContact& c : contacts) {
    const Vec n{c.nx, c.ny, c.nz};
    const Vec ti = trans(c.i), ri = rot(c.i);
    Vec arm{c.arm_i * ri.x, c.arm_i * ri.y, c.arm_i * ri.z};
    Vec rel = ti;
    if (c.j >= 0) {
      const Vec tj = trans(c.j), rj = rot(c.j);
      rel = {ti.x - tj.x, ti.y - tj.y, ti.z - tj.z};
      arm = {arm.x + c.arm_j * rj.x, arm.y + c.arm_j * rj.y, arm.z + c.arm_j * rj.z};
    }
    const Vec spin = cross(n, arm);
    const Vec u{rel.x + spin.x, rel.y + spin.y, rel.z + spin.z};
    const double un = u.x * n.x + u.y * n.y + u.z * n.z;
    const double kn = use_damping ? c.damping_n : c.stiffness_n, kt = use_damping ? c.damping_t : c.stiffness_t;
    // f = S_n (u.n) n + S_t (u - (u.n) n); body i gets B_i^T f, body j gets B_j^T f.
    const Vec f{kt * u.x + (kn - kt) * un * n.x, kt * u.y + (kn - kt) * un * n.y, kt * u.z + (kn - kt) * un * n.z};
    const Vec nf = cross(n, f);  // B_rot^T f = -arm (n x f)
    const auto add = [&](std::int64_t b, double sign, double arm_b) {
      y[6 * b] += sign * f.x * inv_sqrt_mass[b], y[6 * b + 1] += sign * f.y * inv_sqrt_mass[b], y[6 * b + 2] += sign * f.z * inv_sqrt_mass[b];
      y[6 * b + 3] -= arm_b * nf.x * inv_sqrt_inertia[b];
      y[6 * b + 4] -= arm_b * nf.y * inv_sqrt_inertia[b];
      y[6 * b + 5] -= arm_b * nf.z * inv_sqrt_inertia[b];
    };
    add(c.i, 1.0, c.arm_i);
    if (c.j >= 0) add(c.j, -1.0, c.arm_j);
  }
}

// Largest eigenvalue of the symmetric positive semi-definite operator by power iteration with
// the Rayleigh quotient (which approaches the top of the spectrum from below, fast even when the
// top eigenvalues are close together, as in a disordered packing).
double largest_eigenvalue(const std::vector<LinearContact>& contacts, const std::vector<double>& inv_sqrt_mass,
                          const std::vector<double>& inv_sqrt_inertia, const std::vector<std::uint32_t>& ids, bool use_damping,
                          int iterations) {
  const std::size_t n = inv_sqrt_mass.size();
  std::vector<double> w(6 * n), y(6 * n);
  // A start vector fixed by the pebbles' ids (not their storage order, which re-sorting changes).
  for (std::size_t b = 0; b < n; ++b)
    for (std::size_t d = 0; d < 6; ++d) {
      std::uint64_t h = (static_cast<std::uint64_t>(ids[b]) * 6 + d + 1) * 0x9E3779B97F4A7C15ull;
      h ^= h >> 31, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
      w[6 * b + d] = static_cast<double>(h >> 11) * 0x1.0p-53 - 0.5;
    }
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    double norm2 = 0.0;
    for (double v : w) norm2 += v * v;
    if (!(norm2 > 0.0)) return lambda;
    const double inv_norm = 1.0 / std::sqrt(norm2);
    for (double& v : w) v *= inv_norm;
    apply(contacts, inv_sqrt_mass, inv_sqrt_inertia, use_damping, w, y);
    double quotient = 0.0;
    for (std::size_t k = 0; k < w.size(); ++k) quotient += w[k] * y[k];
    lambda = std::max(lambda, quotient);
    w.swap(y);
  }
  return lambda;
}

}  // namespace

NetworkStability estimate_network_stability(const ParticleStore& s, const PairContacts& pairs, const WallContacts& wall_contacts,
                                            const std::vector<PlaneWall>& walls, const ForceSettings& settings, int iterations) {
  NetworkStability result;
  const auto contacts = linearise(s, pairs, wall_contacts, walls, settings);
  result.touching_contacts = contacts.size();
  if (contacts.empty()) {
    result.critical_timestep_s = std::numeric_limits<double>::infinity();
    return result;
  }
  const std::size_t n = s.size();
  std::vector<double> inv_sqrt_mass(n), inv_sqrt_inertia(n);
  for (std::size_t b = 0; b < n; ++b) inv_sqrt_mass[b] = std::sqrt(s.inv_mass[b]), inv_sqrt_inertia[b] = std::sqrt(s.inv_inertia[b]);
  const double omega2 = largest_eigenvalue(contacts, inv_sqrt_mass, inv_sqrt_inertia, s.id, false, iterations);
  const double damping = settings.damping_factor > 0.0
                             ? largest_eigenvalue(contacts, inv_sqrt_mass, inv_sqrt_inertia, s.id, true, iterations)
                             : 0.0;
  result.max_angular_frequency_rad_s = std::sqrt(omega2);
  result.max_damping_rate_1_s = damping;
  result.critical_timestep_s = leapfrog_critical_timestep(result.max_angular_frequency_rad_s, damping);
  return result;
}

}  // namespace pebbledem::dem
