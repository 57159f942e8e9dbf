#include "dem/network_stability.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "common/exact_sum.h"

namespace pebbledem::dem {

double leapfrog_critical_timestep(double omega, double c) {
  // Positive root of omega^2 dt^2 + 2 c dt - 4 = 0, written without cancellation.
  if (omega <= 0.0 && c <= 0.0) return std::numeric_limits<double>::infinity();
  if (omega <= 0.0) return 2.0 / c;
  return 4.0 / (c + std::sqrt(c * c + 4.0 * omega * omega));
}

namespace {

struct Vec {
  double x, y, z;
};
inline Vec cross(const Vec& a, const Vec& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// The touching contacts, linearised, aligned with the contact lists (entry k of the pair list is
// entry k here; `touching` false for the others): the unit normal from the second body to the
// first, the lever arms to the contact point, and the normal and tangential coefficients of the
// stiffness and of the damping operator.
struct LinearContacts {
  std::vector<std::uint8_t> touching;
  std::vector<double> nx, ny, nz, arm_i, arm_j, stiffness_n, stiffness_t, damping_n, damping_t;
  void resize(std::size_t n) {
    touching.assign(n, 0);
    for (auto* v : {&nx, &ny, &nz, &arm_i, &arm_j, &stiffness_n, &stiffness_t, &damping_n, &damping_t}) v->assign(n, 0.0);
  }
  void set(std::size_t k, double x, double y, double z, double ai, double aj, double S_n, double S_t, double g_n, double g_t) {
    touching[k] = 1, nx[k] = x, ny[k] = y, nz[k] = z, arm_i[k] = ai, arm_j[k] = aj;
    stiffness_n[k] = S_n, stiffness_t[k] = S_t, damping_n[k] = g_n, damping_t[k] = g_t;
  }
};

struct Linearised {
  LinearContacts pairs, walls;
  std::size_t touching = 0;
  std::vector<std::uint32_t> first_start;  // the run of owned pebble b as first (the list is sorted by first)
};

Linearised linearise(const ParticleStore& s, const PairContacts& pairs, const WallContacts& wc, const std::vector<PlaneWall>& walls,
                     const ForceSettings& settings) {
  Linearised out;
  out.pairs.resize(pairs.size());
  out.walls.resize(wc.size());
  out.first_start.assign(s.size() + 1, 0);
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (pairs.first[k] < s.size()) ++out.first_start[pairs.first[k] + 1];
  for (std::size_t b = 0; b < s.size(); ++b) out.first_start[b + 1] += out.first_start[b];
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
    out.pairs.set(k, dx / d, dy / d, dz / d, s.radius[i] - 0.5 * delta, s.radius[j] - 0.5 * delta, S_n, S_t,
                  D * std::sqrt(m_star * S_n), D * std::sqrt(m_star * S_t));
    // Counted once over the whole bed: by the rank of the lower-id pebble (all of them serially).
    if (s.is_local(s.pebble_id(i) < s.pebble_id(j) ? i : j)) ++out.touching;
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
    out.walls.set(k, w.normal.x, w.normal.y, w.normal.z, s.radius[i] - 0.5 * delta, 0.0, S_n, S_t, D * std::sqrt(s.mass[i] * S_n),
                  D * std::sqrt(s.mass[i] * S_t));
    ++out.touching;
  }
  return out;
}

// f = S_n (u.n) n + S_t (u - (u.n) n) of contact k for the relative motion u of its contact
// points, and n x f; B_i^T f goes to body i, -B_j^T f to body j (B_rot^T f = -arm (n x f)).
struct ContactLoad {
  std::vector<double> f, nf;  // 3 per contact
};

void contact_loads(const LinearContacts& c, std::size_t k, const double* zi, const double* zj, bool use_damping, ContactLoad& out) {
  const Vec n{c.nx[k], c.ny[k], c.nz[k]};
  Vec arm{c.arm_i[k] * zi[3], c.arm_i[k] * zi[4], c.arm_i[k] * zi[5]};
  Vec rel{zi[0], zi[1], zi[2]};
  if (zj) {
    rel = {zi[0] - zj[0], zi[1] - zj[1], zi[2] - zj[2]};
    arm = {arm.x + c.arm_j[k] * zj[3], arm.y + c.arm_j[k] * zj[4], arm.z + c.arm_j[k] * zj[5]};
  }
  const Vec spin = cross(n, arm);
  const Vec u{rel.x + spin.x, rel.y + spin.y, rel.z + spin.z};
  const double un = u.x * n.x + u.y * n.y + u.z * n.z;
  const double kn = use_damping ? c.damping_n[k] : c.stiffness_n[k], kt = use_damping ? c.damping_t[k] : c.stiffness_t[k];
  const Vec f{kt * u.x + (kn - kt) * un * n.x, kt * u.y + (kn - kt) * un * n.y, kt * u.z + (kn - kt) * un * n.z};
  const Vec nf = cross(n, f);
  out.f[3 * k] = f.x, out.f[3 * k + 1] = f.y, out.f[3 * k + 2] = f.z;
  out.nf[3 * k] = nf.x, out.nf[3 * k + 1] = nf.y, out.nf[3 * k + 2] = nf.z;
}

// y = M^-1/2 A M^-1/2 w over 6 values per owned pebble (translation, then rotation), where A is
// the stiffness (use_damping false) or the damping operator: A = sum over contacts of B^T S B,
// B mapping the bodies' motions to the relative motion of the contact points,
// u = (t_i - t_j) + n x (arm_i theta_i + arm_j theta_j). Each contact's load is computed once,
// then each pebble sums its contacts in the order of the contact lists' gather tables (pairs by
// the partner's id, then walls), so the result does not depend on memory order or on the split
// between ranks; `z` = M^-1/2 w per entry, halo copies included.
void apply(const ParticleStore& s, const PairContacts& pairs, const WallContacts& wc, const Linearised& lin,
           const std::vector<double>& inv_sqrt_mass, const std::vector<double>& inv_sqrt_inertia, bool use_damping,
           const std::vector<double>& z, std::vector<double>& y, ContactLoad& pair_load, ContactLoad& wall_load) {
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (lin.pairs.touching[k])
      contact_loads(lin.pairs, k, &z[6 * s.owner[pairs.first[k]]], &z[6 * s.owner[pairs.second[k]]], use_damping, pair_load);
  for (std::size_t k = 0; k < wc.size(); ++k)
    if (lin.walls.touching[k]) contact_loads(lin.walls, k, &z[6 * wc.pebble[k]], nullptr, use_damping, wall_load);
  const std::size_t n = s.size();
  for (std::size_t b = 0; b < n; ++b) {
    double t[6] = {0, 0, 0, 0, 0, 0};
    const auto add = [&](const ContactLoad& load, std::size_t k, double sign, double arm_b) {
      t[0] += sign * load.f[3 * k] * inv_sqrt_mass[b], t[1] += sign * load.f[3 * k + 1] * inv_sqrt_mass[b];
      t[2] += sign * load.f[3 * k + 2] * inv_sqrt_mass[b];
      t[3] -= arm_b * load.nf[3 * k] * inv_sqrt_inertia[b];
      t[4] -= arm_b * load.nf[3 * k + 1] * inv_sqrt_inertia[b];
      t[5] -= arm_b * load.nf[3 * k + 2] * inv_sqrt_inertia[b];
    };
    // Partners in increasing id: those b is second of (its gather list), then its run as first.
    for (std::uint32_t e = pairs.gather_start[b]; e < pairs.gather_start[b + 1]; ++e) {
      const std::size_t k = pairs.gather_index[e];
      if (lin.pairs.touching[k]) add(pair_load, k, -1.0, lin.pairs.arm_j[k]);
    }
    for (std::size_t k = lin.first_start[b]; k < lin.first_start[b + 1]; ++k)
      if (lin.pairs.touching[k]) add(pair_load, k, 1.0, lin.pairs.arm_i[k]);
    for (std::uint32_t e = wc.gather_start[b]; e < wc.gather_start[b + 1]; ++e) {
      const std::size_t k = wc.gather_index[e];
      if (lin.walls.touching[k]) add(wall_load, k, 1.0, lin.walls.arm_i[k]);
    }
    for (int d = 0; d < 6; ++d) y[6 * b + static_cast<std::size_t>(d)] = t[d];
  }
}

// Exact (order-free) sum of a * b over the owned pebbles' values, over all ranks.
double dot(const std::vector<double>& a, const std::vector<double>& b, std::size_t count, SubdomainExchange* exchange) {
  ExactSum sum[1];
  sum[0].add_products(a.data(), b.data(), count);
  if (exchange) exchange->sum(sum, {});
  return sum[0].value();
}

// Largest eigenvalue of the symmetric positive semi-definite operator by power iteration with
// the Rayleigh quotient (which approaches the top of the spectrum from below, fast even when the
// top eigenvalues are close together, as in a disordered packing).
double largest_eigenvalue(const ParticleStore& s, const PairContacts& pairs, const WallContacts& wc, const Linearised& lin,
                          const std::vector<double>& inv_sqrt_mass, const std::vector<double>& inv_sqrt_inertia, bool use_damping,
                          int iterations, SubdomainExchange* exchange) {
  const std::size_t n = s.size(), m = s.extended_size();
  std::vector<double> w(6 * n), y(6 * n), z(6 * m, 0.0);
  ContactLoad pair_load{std::vector<double>(3 * pairs.size()), std::vector<double>(3 * pairs.size())};
  ContactLoad wall_load{std::vector<double>(3 * wc.size()), std::vector<double>(3 * wc.size())};
  // A start vector fixed by the pebbles' ids (not their storage order, which re-sorting changes).
  for (std::size_t b = 0; b < n; ++b)
    for (std::size_t d = 0; d < 6; ++d) {
      std::uint64_t h = (static_cast<std::uint64_t>(s.id[b]) * 6 + d + 1) * 0x9E3779B97F4A7C15ull;
      h ^= h >> 31, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
      w[6 * b + d] = static_cast<double>(h >> 11) * 0x1.0p-53 - 0.5;
    }
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    const double norm2 = dot(w, w, 6 * n, exchange);
    if (!(norm2 > 0.0)) return lambda;
    const double inv_norm = 1.0 / std::sqrt(norm2);
    for (double& v : w) v *= inv_norm;
    for (std::size_t b = 0; b < n; ++b)
      for (std::size_t d = 0; d < 6; ++d) z[6 * b + d] = w[6 * b + d] * (d < 3 ? inv_sqrt_mass[b] : inv_sqrt_inertia[b]);
    if (exchange) exchange->exchange_field(z, 6);  // the halo copies' values, from their ranks
    apply(s, pairs, wc, lin, inv_sqrt_mass, inv_sqrt_inertia, use_damping, z, y, pair_load, wall_load);
    lambda = std::max(lambda, dot(w, y, 6 * n, exchange));
    w.swap(y);
  }
  return lambda;
}

}  // namespace

NetworkStability estimate_network_stability(const ParticleStore& s, const PairContacts& pairs, const WallContacts& wall_contacts,
                                            const std::vector<PlaneWall>& walls, const ForceSettings& settings, int iterations,
                                            SubdomainExchange* exchange) {
  NetworkStability result;
  const Linearised lin = linearise(s, pairs, wall_contacts, walls, settings);
  const std::uint64_t touching = exchange ? exchange->sum(static_cast<std::uint64_t>(lin.touching)) : lin.touching;
  result.touching_contacts = touching;
  if (touching == 0) {
    result.critical_timestep_s = std::numeric_limits<double>::infinity();
    return result;
  }
  const std::size_t n = s.size();
  std::vector<double> inv_sqrt_mass(n), inv_sqrt_inertia(n);
  for (std::size_t b = 0; b < n; ++b) inv_sqrt_mass[b] = std::sqrt(s.inv_mass[b]), inv_sqrt_inertia[b] = std::sqrt(s.inv_inertia[b]);
  const double omega2 = largest_eigenvalue(s, pairs, wall_contacts, lin, inv_sqrt_mass, inv_sqrt_inertia, false, iterations, exchange);
  const double damping = settings.damping_factor > 0.0
                             ? largest_eigenvalue(s, pairs, wall_contacts, lin, inv_sqrt_mass, inv_sqrt_inertia, true, iterations, exchange)
                             : 0.0;
  result.max_angular_frequency_rad_s = std::sqrt(omega2);
  result.max_damping_rate_1_s = damping;
  result.critical_timestep_s = leapfrog_critical_timestep(result.max_angular_frequency_rad_s, damping);
  return result;
}

}  // namespace pebbledem::dem
