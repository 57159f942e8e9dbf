#include "dem/network_stability.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include "common/exact_sum.h"
#include "common/vector_capacity.h"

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

}  // namespace

// The touching contacts, linearised and packed (the lists' candidates that are apart left out):
// the bodies' entries in the iterate (`z`, 6 values an entry; the first body's owner for pairs,
// the pebble for walls), the unit normal from the second body to the first, the lever arms to the
// contact point, the normal and tangential coefficients of the operator (the stiffness, then,
// after to_damping, the damping) and each contact's load f (3 values) of the current iteration.
// Its moment n x f is not stored: each body's sum takes it from f and n.
// In single precision (48 B a contact against 88): the operator is then one within a relative
// 6e-8 of the contacts' own, far inside what 25 power iterations resolve, and still symmetric
// (both bodies read the one rounded load), so the estimate stays a lower bound of its top
// eigenvalue. The arithmetic is double; the check's buffers were the largest moment of a run's
// memory (docs/performance.md, "A run's memory, session 26").
struct LinearContacts {
  std::vector<std::uint32_t> body_i, body_j;
  std::vector<float> n, f;  // 3 values a contact, side by side (a pebble's sum reads both at once)
  std::vector<float> arm_i, arm_j, coeff_n, coeff_t;
  // Empties the arrays, with room for `count` contacts (and their loads): an eighth more where
  // the buffers stay for the next check (`headroom`), else just that.
  void clear(std::size_t count, bool headroom) {
    const auto reserve = [headroom](auto& v, std::size_t size) {
      v.clear();
      if (headroom) reserve_with_headroom(v, size);
      else v.reserve(size);
    };
    reserve(body_i, count), reserve(body_j, count);
    reserve(arm_i, count), reserve(arm_j, count), reserve(coeff_n, count), reserve(coeff_t, count);
    reserve(n, 3 * count), reserve(f, 3 * count);
  }
  std::size_t size() const { return arm_i.size(); }
  void push(std::uint32_t i, std::uint32_t j, double x, double y, double z, double ai, double aj, double S_n, double S_t) {
    body_i.push_back(i), body_j.push_back(j);
    n.push_back(static_cast<float>(x)), n.push_back(static_cast<float>(y)), n.push_back(static_cast<float>(z));
    arm_i.push_back(static_cast<float>(ai)), arm_j.push_back(static_cast<float>(aj));
    coeff_n.push_back(static_cast<float>(S_n)), coeff_t.push_back(static_cast<float>(S_t));
  }
};

struct NetworkStabilityWorkspace::Impl {
  LinearContacts pairs, walls;
  std::size_t touching = 0;  // counted once over the whole bed
  // Per owned pebble, its touching contacts in the order its sum visits them (the gather tables'
  // order: the pairs it is second of, its run as first, its walls): the packed contact's index
  // times 4 plus the role (0: pair as first, 1: pair as second, 2: wall).
  std::vector<std::uint32_t> visit_start, visit;
  // Single precision, as the contacts (LinearContacts); z double, for the halo exchange.
  std::vector<float> inv_sqrt_mass, inv_sqrt_inertia;
  std::vector<float> w;   // the iterate (overwritten by its image)
  std::vector<float> z;         // scaled per entry, M^-1/2 w, halo copies included (ScaledIterate)
  std::vector<double> z_halo;   // z in doubles for the halo exchange (split runs only)
  bool kept = false;  // the buffers stay for the next check (linearise: kKeepBuffersBelowPebbles)
};

NetworkStabilityWorkspace::NetworkStabilityWorkspace() : impl_(std::make_unique<Impl>()) {}
NetworkStabilityWorkspace::~NetworkStabilityWorkspace() = default;
NetworkStabilityWorkspace::NetworkStabilityWorkspace(NetworkStabilityWorkspace&&) noexcept = default;
NetworkStabilityWorkspace& NetworkStabilityWorkspace::operator=(NetworkStabilityWorkspace&&) noexcept = default;

std::size_t NetworkStabilityWorkspace::bytes() const {
  const Impl& m = *impl_;
  std::size_t total = 0;
  const auto add = [&total](const auto& v) { total += v.capacity() * sizeof(v[0]); };
  for (const LinearContacts* c : {&m.pairs, &m.walls}) {
    add(c->body_i), add(c->body_j);
    for (const auto* v : {&c->n, &c->f, &c->arm_i, &c->arm_j, &c->coeff_n, &c->coeff_t}) add(*v);
  }
  add(m.visit_start), add(m.visit);
  add(m.inv_sqrt_mass), add(m.inv_sqrt_inertia), add(m.w), add(m.z), add(m.z_halo);
  return total;
}

namespace {

using Work = NetworkStabilityWorkspace::Impl;
constexpr std::uint32_t kApart = 0xFFFFFFFFu;
// Buffers stay between checks for beds of fewer pebbles than this, up to this size (bed A.1 at
// 3 MPa: 3.5 MB, 432 B a pebble). A larger bed's go back after each check: held between checks,
// they would sit under every other peak of its run. Both bounds: by the bytes alone, a lightly
// loaded bed of 64,000 pebbles (few contacts touch) kept 7.9 MB, 124 B a pebble, under the block
// undo of every step (docs/performance.md, "A run's memory, session 27").
constexpr std::size_t kKeepBuffersBelowPebbles = 20000;
constexpr std::size_t kKeepBuffersBelowBytes = std::size_t{8} << 20;
enum Role : std::uint32_t { as_first = 0, as_second = 1, as_wall = 2 };

void linearise(const ParticleStore& s, const PairContacts& pairs, const WallContacts& wc, const std::vector<PlaneWall>& walls,
               Work& out) {
  std::size_t touching_pairs = 0, touching_walls = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) touching_pairs += pairs.overlap[k] > 0.0;
  for (std::size_t k = 0; k < wc.size(); ++k) touching_walls += wc.overlap[k] > 0.0;
  // Buffers that go back after the check need no room to grow (kKeepBuffersBelowBytes; the
  // workspace's bytes() will be about this, less a split run's z).
  const bool kept = s.size() < kKeepBuffersBelowPebbles &&
                    56 * touching_pairs + 52 * touching_walls + 60 * s.size() < kKeepBuffersBelowBytes;
  out.kept = kept;
  out.pairs.clear(touching_pairs, kept), out.walls.clear(touching_walls, kept);
  out.touching = 0;
  // A pair's packed index (or kApart), for the visits below: scratch, freed before the iterations.
  std::vector<std::uint32_t> packed_of_pair(pairs.size(), kApart);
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
    const double a = std::sqrt(R_star * delta);
    const double S_n = 2.0 * E_star * a, S_t = 8.0 * G_star * a;
    packed_of_pair[k] = static_cast<std::uint32_t>(out.pairs.size());
    out.pairs.push(s.owner[i], s.owner[j], dx / d, dy / d, dz / d, s.radius[i] - 0.5 * delta, s.radius[j] - 0.5 * delta, S_n, S_t);
    // Counted once over the whole bed: by the rank of the lower-id pebble (all of them serially).
    if (s.is_local(s.pebble_id(i) < s.pebble_id(j) ? i : j)) ++out.touching;
  }
  std::vector<std::uint32_t> packed_of_wall(wc.size(), kApart);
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
    packed_of_wall[k] = static_cast<std::uint32_t>(out.walls.size());
    out.walls.push(static_cast<std::uint32_t>(i), 0, w.normal.x, w.normal.y, w.normal.z, s.radius[i] - 0.5 * delta, 0.0, S_n, S_t);
    ++out.touching;
  }
  // Each owned pebble's visits, in the order of the sum of dem/contact_forces: partners in
  // increasing id (those it is second of through its gather list, then its run as first: the
  // list is sorted by first), then its wall contacts.
  // Lists emptied since the last build (pebbles just removed: Simulation::remove_particles) have
  // no gather tables, and no contacts to visit.
  const std::size_t n = s.size();
  const bool pair_tables = pairs.gather_start.size() == n + 1, wall_tables = wc.gather_start.size() == n + 1;
  out.visit_start.assign(n + 1, 0);
  out.visit.clear();
  if (kept) reserve_with_headroom(out.visit, 2 * out.pairs.size() + out.walls.size());
  else out.visit.reserve(2 * out.pairs.size() + out.walls.size());
  std::size_t run = 0;  // the first pair of pebble b's run as first
  for (std::size_t b = 0; b < n; ++b) {
    for (std::uint32_t e = pair_tables ? pairs.gather_start[b] : 0; pair_tables && e < pairs.gather_start[b + 1]; ++e) {
      const std::uint32_t c = packed_of_pair[pairs.gather_index[e]];
      if (c != kApart) out.visit.push_back(4 * c + as_second);
    }
    while (run < pairs.size() && pairs.first[run] < b) ++run;
    for (; run < pairs.size() && pairs.first[run] == b; ++run) {
      const std::uint32_t c = packed_of_pair[run];
      if (c != kApart) out.visit.push_back(4 * c + as_first);
    }
    for (std::uint32_t e = wall_tables ? wc.gather_start[b] : 0; wall_tables && e < wc.gather_start[b + 1]; ++e) {
      const std::uint32_t c = packed_of_wall[wc.gather_index[e]];
      if (c != kApart) out.visit.push_back(4 * c + as_wall);
    }
    out.visit_start[b + 1] = static_cast<std::uint32_t>(out.visit.size());
  }
}

// The coefficients become the damping operator's, gamma = damping_factor sqrt(m* S), m* of
// the two bodies (the pebble's mass for a wall), as the force kernel's.
void to_damping(LinearContacts& c, const std::vector<double>& mass, bool pairs, double damping_factor) {
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double m_i = mass[c.body_i[k]];
    const double m_star = pairs ? m_i * mass[c.body_j[k]] / (m_i + mass[c.body_j[k]]) : m_i;
    c.coeff_n[k] = static_cast<float>(damping_factor * std::sqrt(m_star * static_cast<double>(c.coeff_n[k])));
    c.coeff_t[k] = static_cast<float>(damping_factor * std::sqrt(m_star * static_cast<double>(c.coeff_t[k])));
  }
}

// A body's six values of the scaled iterate M^-1/2 w, rounded to single precision once an
// iteration (fill: the owned pebbles'; a split run's halo copies get theirs from their ranks,
// exactly, through doubles: the same bits on any split).
struct ScaledIterate {
  Work& work;
  void fill(std::size_t owned, SubdomainExchange* exchange) const {
    for (std::size_t b = 0; b < owned; ++b) {
      const float* w = &work.w[6 * b];
      const double im = work.inv_sqrt_mass[b], ii = work.inv_sqrt_inertia[b];
      float* z = &work.z[6 * b];
      for (int d = 0; d < 3; ++d) z[d] = static_cast<float>(w[d] * im), z[d + 3] = static_cast<float>(w[d + 3] * ii);
    }
    if (!exchange) return;
    work.z_halo.assign(work.z.begin(), work.z.end());
    exchange->exchange_field(work.z_halo, 6);
    std::copy(work.z_halo.begin() + static_cast<std::ptrdiff_t>(6 * owned), work.z_halo.end(),
              work.z.begin() + static_cast<std::ptrdiff_t>(6 * owned));
  }
  void of(std::size_t body, double out[6]) const { std::copy_n(&work.z[6 * body], 6, out); }
};

// f = k_n (u.n) n + k_t (u - (u.n) n) of every packed contact for the relative motion u of its
// contact points; B_i^T f goes to body i, -B_j^T f to body j (B_rot^T f = -arm (n x f)).
void contact_loads(LinearContacts& c, const ScaledIterate& z, bool with_second_body) {
  const std::size_t count = c.size();
  c.f.resize(3 * count);
  double zi[6], zj[6];
  for (std::size_t k = 0; k < count; ++k) {
    z.of(c.body_i[k], zi);
    const Vec n{c.n[3 * k], c.n[3 * k + 1], c.n[3 * k + 2]};
    Vec arm{c.arm_i[k] * zi[3], c.arm_i[k] * zi[4], c.arm_i[k] * zi[5]};
    Vec rel{zi[0], zi[1], zi[2]};
    if (with_second_body) {
      z.of(c.body_j[k], zj);
      rel = {zi[0] - zj[0], zi[1] - zj[1], zi[2] - zj[2]};
      arm = {arm.x + c.arm_j[k] * zj[3], arm.y + c.arm_j[k] * zj[4], arm.z + c.arm_j[k] * zj[5]};
    }
    const Vec spin = cross(n, arm);
    const Vec u{rel.x + spin.x, rel.y + spin.y, rel.z + spin.z};
    const double un = u.x * n.x + u.y * n.y + u.z * n.z;
    const double kn = c.coeff_n[k], kt = c.coeff_t[k];
    c.f[3 * k] = static_cast<float>(kt * u.x + (kn - kt) * un * n.x);
    c.f[3 * k + 1] = static_cast<float>(kt * u.y + (kn - kt) * un * n.y);
    c.f[3 * k + 2] = static_cast<float>(kt * u.z + (kn - kt) * un * n.z);
  }
}

// w := M^-1/2 A M^-1/2 w over 6 values per owned pebble (translation, then rotation), where A is
// the operator of the coefficients (stiffness or damping): A = sum over contacts of B^T S B, B
// mapping the bodies' motions to the relative motion of the contact points,
// u = (t_i - t_j) + n x (arm_i theta_i + arm_j theta_j). Each contact's load is computed once,
// then each pebble sums its contacts in the order of the contact lists' gather tables (pairs by
// the partner's id, then walls), so the result does not depend on memory order or on the split
// between ranks; `z` gives M^-1/2 w per entry, halo copies included. `w_dot_image` gets the
// exact sum of w . (A w), taken a chunk of pebbles at a time before the image overwrites w.
void apply(std::size_t n, Work& work, const ScaledIterate& z, ExactSum& w_dot_image) {
  contact_loads(work.pairs, z, true);
  contact_loads(work.walls, z, false);
  const float* const f_of[3] = {work.pairs.f.data(), work.pairs.f.data(), work.walls.f.data()};
  const float* const n_of[3] = {work.pairs.n.data(), work.pairs.n.data(), work.walls.n.data()};
  const float* const arm_of[3] = {work.pairs.arm_i.data(), work.pairs.arm_j.data(), work.walls.arm_i.data()};
  const std::uint32_t* visit = work.visit.data();
  constexpr std::size_t kChunk = 512;  // 3,072 terms: the exact sum flushes its bins every 1,024
  double image[6 * kChunk], w_chunk[6 * kChunk];
  for (std::size_t b0 = 0; b0 < n; b0 += kChunk) {
    const std::size_t b1 = std::min(n, b0 + kChunk);
    for (std::size_t b = b0; b < b1; ++b) {
      const double im = work.inv_sqrt_mass[b], ii = work.inv_sqrt_inertia[b];
      double t[6] = {0, 0, 0, 0, 0, 0};
      for (std::uint32_t e = work.visit_start[b]; e < work.visit_start[b + 1]; ++e) {
        const std::uint32_t role = visit[e] & 3u;
        const std::size_t k = visit[e] >> 2;
        const double sign = role == as_second ? -1.0 : 1.0, arm_b = arm_of[role][k];
        const float* fk = f_of[role] + 3 * k;
        const float* nk = n_of[role] + 3 * k;
        const Vec f{fk[0], fk[1], fk[2]};
        const Vec nf = cross(Vec{nk[0], nk[1], nk[2]}, f);
        t[0] += sign * f.x * im, t[1] += sign * f.y * im, t[2] += sign * f.z * im;
        t[3] -= arm_b * nf.x * ii, t[4] -= arm_b * nf.y * ii, t[5] -= arm_b * nf.z * ii;
      }
      for (int d = 0; d < 6; ++d) image[6 * (b - b0) + static_cast<std::size_t>(d)] = t[d];
    }
    float* w = work.w.data() + 6 * b0;
    std::copy(w, w + 6 * (b1 - b0), w_chunk);
    w_dot_image.add_products(w_chunk, image, 6 * (b1 - b0));
    for (std::size_t e = 0; e < 6 * (b1 - b0); ++e) w[e] = static_cast<float>(image[e]);
  }
}

// Exact (order-free) sum of v . v over the owned pebbles' values, over all ranks.
double norm2(const std::vector<float>& v, std::size_t count, SubdomainExchange* exchange) {
  ExactSum sum[1];
  constexpr std::size_t kChunk = 3072;
  double chunk[kChunk];
  for (std::size_t at = 0; at < count; at += kChunk) {
    const std::size_t size = std::min(kChunk, count - at);
    std::copy(v.data() + at, v.data() + at + size, chunk);
    sum[0].add_products(chunk, chunk, size);
  }
  if (exchange) exchange->sum(sum, {});
  return sum[0].value();
}

// Largest eigenvalue of the symmetric positive semi-definite operator by power iteration with
// the Rayleigh quotient (which approaches the top of the spectrum from below, fast even when the
// top eigenvalues are close together, as in a disordered packing).
double largest_eigenvalue(const ParticleStore& s, int iterations, SubdomainExchange* exchange, Work& work) {
  const std::size_t n = s.size(), m = s.extended_size();
  work.w.resize(6 * n);
  const ScaledIterate z{work};
  work.z.assign(6 * (exchange ? m : n), 0.0f);  // serially every body is an owned pebble
  std::vector<float>& w = work.w;
  // A start vector fixed by the pebbles' ids (not their storage order, which re-sorting changes).
  for (std::size_t b = 0; b < n; ++b)
    for (std::size_t d = 0; d < 6; ++d) {
      std::uint64_t h = (static_cast<std::uint64_t>(s.id[b]) * 6 + d + 1) * 0x9E3779B97F4A7C15ull;
      h ^= h >> 31, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
      w[6 * b + d] = static_cast<float>(static_cast<double>(h >> 11) * 0x1.0p-53 - 0.5);
    }
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    const double length2 = norm2(w, 6 * n, exchange);
    if (!(length2 > 0.0)) return lambda;
    const double inv_norm = 1.0 / std::sqrt(length2);
    for (float& v : w) v = static_cast<float>(v * inv_norm);
    z.fill(n, exchange);
    ExactSum w_dot_image[1];
    apply(n, work, z, w_dot_image[0]);
    if (exchange) exchange->sum(w_dot_image, {});
    lambda = std::max(lambda, w_dot_image[0].value());
  }
  return lambda;
}

}  // namespace

NetworkStability estimate_network_stability(const ParticleStore& s, const PairContacts& pairs, const WallContacts& wall_contacts,
                                            const std::vector<PlaneWall>& walls, const ForceSettings& settings, int iterations,
                                            SubdomainExchange* exchange, NetworkStabilityWorkspace* workspace) {
  NetworkStabilityWorkspace local;
  Work& work = workspace ? *workspace->impl_ : *local.impl_;
  // A large bed's buffers go back after each check: between checks its memory is the engine's
  // (about 430 bytes a pebble held for a check of a few tens of milliseconds every 1,000 steps),
  // and their page faults cost a large bed the same share of the check as a small one.
  struct Release {
    NetworkStabilityWorkspace* workspace;
    ~Release() {
      if (workspace && !workspace->impl_->kept) *workspace->impl_ = Work{};
    }
  } release{workspace};
  NetworkStability result;
  linearise(s, pairs, wall_contacts, walls, work);
  const std::uint64_t touching = exchange ? exchange->sum(static_cast<std::uint64_t>(work.touching)) : work.touching;
  result.touching_contacts = touching;
  if (touching == 0) {
    result.critical_timestep_s = std::numeric_limits<double>::infinity();
    return result;
  }
  const std::size_t n = s.size();
  work.inv_sqrt_mass.resize(n), work.inv_sqrt_inertia.resize(n);
  for (std::size_t b = 0; b < n; ++b)
    work.inv_sqrt_mass[b] = static_cast<float>(std::sqrt(inverse_mass(s.mass[b]))),
    work.inv_sqrt_inertia[b] = static_cast<float>(std::sqrt(inverse_inertia(s.mass[b], s.radius[b])));
  const double omega2 = largest_eigenvalue(s, iterations, exchange, work);
  double damping = 0.0;
  if (settings.damping_factor > 0.0) {
    to_damping(work.pairs, s.mass, true, settings.damping_factor), to_damping(work.walls, s.mass, false, settings.damping_factor);
    damping = largest_eigenvalue(s, iterations, exchange, work);
  }
  result.max_angular_frequency_rad_s = std::sqrt(omega2);
  result.max_damping_rate_1_s = damping;
  result.critical_timestep_s = leapfrog_critical_timestep(result.max_angular_frequency_rad_s, damping);
  return result;
}

}  // namespace pebbledem::dem
