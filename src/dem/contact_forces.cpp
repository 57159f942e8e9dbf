#include "dem/contact_forces.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dem/simd.h"

namespace pebbledem::dem {
using physics::ContactGeometry;
using physics::ContactLaw;
using physics::ContactPair;
using physics::TangentialHistory;

namespace {

// The pebble-pebble kernel on pairs [begin, end): branch-free (apart pairs run the same arithmetic
// with zero overlap and are masked to exact zeros), over flat arrays, so that it vectorises; one
// thread's share of the list per call.
// Material terms of pair k: mixed from the pebbles (the same expressions as PairConstants).
struct MixOnTheFly {
  const double* __restrict radius;
  const double* __restrict elastic;
  const double* __restrict shear;
  const double* __restrict mass;
  PEBBLEDEM_ALWAYS_INLINE ContactPair operator()(std::size_t /*k*/, std::size_t i, std::size_t j) const {
    return {1.0 / (elastic[i] + elastic[j]), 1.0 / (shear[i] + shear[j]), radius[i] * radius[j] / (radius[i] + radius[j]),
            std::sqrt(mass[i] * mass[j] / (mass[i] + mass[j]))};
  }
};
struct Precomputed {
  const double* __restrict radius;
  const double* __restrict E_star;
  const double* __restrict G_star;
  const double* __restrict sqrt_m_star;
  PEBBLEDEM_ALWAYS_INLINE ContactPair operator()(std::size_t k, std::size_t i, std::size_t j) const {
    return {E_star[k], G_star[k], radius[i] * radius[j] / (radius[i] + radius[j]), sqrt_m_star[k]};
  }
};

template <class Mix>
PEBBLEDEM_ALWAYS_INLINE void pair_kernel_body(std::size_t begin, std::size_t end, const ParticleStore& s, const ContactLaw law, double dt,
                             PairContacts& c, const Mix mix) {
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict z = s.z.data();
  const double* __restrict vx = s.vx.data();
  const double* __restrict vy = s.vy.data();
  const double* __restrict vz = s.vz.data();
  const double* __restrict wx = s.wx.data();
  const double* __restrict wy = s.wy.data();
  const double* __restrict wz = s.wz.data();
  const double* __restrict radius = s.radius.data();
  const std::uint32_t* __restrict first = c.first.data();
  const std::uint32_t* __restrict second = c.second.data();
  double* __restrict sx = c.shear_x.data();
  double* __restrict sy = c.shear_y.data();
  double* __restrict sz = c.shear_z.data();
  double* __restrict fx = c.force_x.data();
  double* __restrict fy = c.force_y.data();
  double* __restrict fz = c.force_z.data();
  double* __restrict fn = c.normal_force.data();
  double* __restrict ov = c.overlap.data();
  double* __restrict ax = c.arm_x.data();
  double* __restrict ay = c.arm_y.data();
  double* __restrict az = c.arm_z.data();
#pragma omp simd
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t i = first[k], j = second[k];
    const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double reach = radius[i] + radius[j];
    // Apart: the spring is released (LIGGGHTS resets history when a contact opens).
    const bool touching = r2 < reach * reach;
    const double distance = std::sqrt(r2);
    const double inv_distance = 1.0 / distance;
    ContactGeometry g;
    g.nx = dx * inv_distance, g.ny = dy * inv_distance, g.nz = dz * inv_distance;
    g.overlap = touching ? reach - distance : 0.0;
    // Contact-point relative velocity: v_i - v_j + n x (c_i w_i + c_j w_j), with the lever arms
    // c = r - delta/2 to the middle of the overlap (LIGGGHTS' cri, crj). Both pebbles' contact
    // points then coincide, so the tangential force pair exerts no net moment and angular
    // momentum is conserved; arms of the full radii r lose O(delta/r) of it in every impact.
    const double c_i = radius[i] - 0.5 * g.overlap, c_j = radius[j] - 0.5 * g.overlap;
    const double arm_x = c_i * wx[i] + c_j * wx[j];
    const double arm_y = c_i * wy[i] + c_j * wy[j];
    const double arm_z = c_i * wz[i] + c_j * wz[j];
    g.vx = vx[i] - vx[j] + (g.ny * arm_z - g.nz * arm_y);
    g.vy = vy[i] - vy[j] + (g.nz * arm_x - g.nx * arm_z);
    g.vz = vz[i] - vz[j] + (g.nx * arm_y - g.ny * arm_x);
    const ContactPair pair = mix(k, i, j);
    TangentialHistory xi{sx[k], sy[k], sz[k]};
    const auto f = physics::evaluate_hertz_mindlin(g, pair, law, xi, dt);
    sx[k] = touching ? xi.x : 0.0;
    sy[k] = touching ? xi.y : 0.0;
    sz[k] = touching ? xi.z : 0.0;
    fn[k] = touching ? f.normal : 0.0;
    ov[k] = g.overlap;
    fx[k] = touching ? f.normal * g.nx + f.tx : 0.0;
    fy[k] = touching ? f.normal * g.ny + f.ty : 0.0;
    fz[k] = touching ? f.normal * g.nz + f.tz : 0.0;
    ax[k] = touching ? g.ny * f.tz - g.nz * f.ty : 0.0;
    ay[k] = touching ? g.nz * f.tx - g.nx * f.tz : 0.0;
    az[k] = touching ? g.nx * f.ty - g.ny * f.tx : 0.0;
  }
}

PEBBLEDEM_SIMD_CLONES
void pair_kernel(std::size_t begin, std::size_t end, const ParticleStore& s, const ContactLaw law, double dt,
                 PairContacts& c) {
  pair_kernel_body(begin, end, s, law, dt, c,
                   MixOnTheFly{s.radius.data(), s.elastic_compliance.data(), s.shear_compliance.data(), s.mass.data()});
}

PEBBLEDEM_SIMD_CLONES
void pair_kernel(std::size_t begin, std::size_t end, const ParticleStore& s, const ContactLaw law, double dt,
                 PairContacts& c, const PairConstants& m) {
  pair_kernel_body(begin, end, s, law, dt, c,
                   Precomputed{s.radius.data(), m.E_star.data(), m.G_star.data(), m.sqrt_m_star.data()});
}

void rolling_torques(std::size_t begin, std::size_t end, const ParticleStore& s, const ForceSettings& settings,
                     PairContacts& c);
void first_runs(const PairContacts& pairs, std::size_t n, std::vector<std::uint32_t>& start);

}  // namespace

void PairConstants::compute(const ParticleStore& s, const PairContacts& pairs) {
  const std::size_t count = pairs.size();
  for (auto* v : {&E_star, &G_star, &sqrt_m_star}) v->resize(count);
  const MixOnTheFly mix{s.radius.data(), s.elastic_compliance.data(), s.shear_compliance.data(), s.mass.data()};
  const auto n = static_cast<std::ptrdiff_t>(count);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t kk = 0; kk < n; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const ContactPair p = mix(k, pairs.first[k], pairs.second[k]);
    E_star[k] = p.E_star, G_star[k] = p.G_star, sqrt_m_star[k] = p.sqrt_m_star;
  }
  first_runs(pairs, s.size(), first_start);
}

void compute_pair_forces(const ParticleStore& s, const ForceSettings& settings, double dt, PairContacts& c) {
  const ContactLaw law{settings.friction, settings.damping_factor, settings.limit_force};
  const std::size_t count = c.size();
#pragma omp parallel
  {
    // Contiguous shares of the list; each pair's result does not depend on who computes it.
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
    pair_kernel(count * t / nt, count * (t + 1) / nt, s, law, dt, c);
  }
  if (settings.rolling_friction > 0.0 && !c.roll_x.empty()) {
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < count; b += 2048) rolling_torques(b, std::min(count, b + 2048), s, settings, c);
  }
}


void compute_pair_forces(const ParticleStore& s, const ForceSettings& settings, double dt, PairContacts& c,
                         const PairConstants& constants) {
  const ContactLaw law{settings.friction, settings.damping_factor, settings.limit_force};
  const std::size_t count = c.size();
#pragma omp parallel
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
    pair_kernel(count * t / nt, count * (t + 1) / nt, s, law, dt, c, constants);
  }
  if (settings.rolling_friction > 0.0 && !c.roll_x.empty()) {
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < count; b += 2048) rolling_torques(b, std::min(count, b + 2048), s, settings, c);
  }
}


namespace {
// Rolling resistance (off by default) from the normal forces just computed for pairs
// [begin, end); apart pairs have F_n = 0 and so no torque.
void rolling_torques(std::size_t begin, std::size_t end, const ParticleStore& s, const ForceSettings& settings,
                     PairContacts& c) {
  if (!(settings.rolling_friction > 0.0) || c.roll_x.empty()) return;
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t i = c.first[k], j = c.second[k];
    if (c.normal_force[k] == 0.0 && c.overlap[k] == 0.0) {
      c.roll_x[k] = c.roll_y[k] = c.roll_z[k] = 0.0;
      continue;
    }
    const double R_star = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
    const auto m = physics::rolling_resistance_torque(settings.rolling_friction, R_star, c.normal_force[k], s.wx[i] - s.wx[j],
                                                      s.wy[i] - s.wy[j], s.wz[i] - s.wz[j]);
    c.roll_x[k] = m.x, c.roll_y[k] = m.y, c.roll_z[k] = m.z;
  }
}
}  // namespace

namespace {

// One pebble-wall contact (the walls are few, so this stays a plain loop body).
inline void wall_contact(std::size_t k, const ParticleStore& s, const std::vector<PlaneWall>& walls,
                         const ForceSettings& settings, double dt, bool rolling, WallContacts& c) {
  const std::size_t i = c.pebble[k];
  const PlaneWall& w = walls[c.wall[k]];
  const double gap = w.distance(s.x[i], s.y[i], s.z[i]);
  if (!w.active || gap >= s.radius[i]) {
    c.shear_x[k] = c.shear_y[k] = c.shear_z[k] = 0.0;
    c.force_x[k] = c.force_y[k] = c.force_z[k] = c.normal_force[k] = c.overlap[k] = 0.0;
    c.arm_x[k] = c.arm_y[k] = c.arm_z[k] = 0.0;
    if (rolling) c.roll_x[k] = c.roll_y[k] = c.roll_z[k] = 0.0;
    return;
  }
  ContactGeometry g;
  g.nx = w.normal.x, g.ny = w.normal.y, g.nz = w.normal.z;
  g.overlap = s.radius[i] - gap;
  const double r = s.radius[i];
  const double arm = r - 0.5 * g.overlap;  // lever arm as LIGGGHTS' wall contacts (cr = r - delta/2)
  // The wall moves along its normal; its contact point does not rotate.
  g.vx = s.vx[i] - w.velocity * g.nx + arm * (g.ny * s.wz[i] - g.nz * s.wy[i]);
  g.vy = s.vy[i] - w.velocity * g.ny + arm * (g.nz * s.wx[i] - g.nx * s.wz[i]);
  g.vz = s.vz[i] - w.velocity * g.nz + arm * (g.nx * s.wy[i] - g.ny * s.wx[i]);
  const ContactPair pair{1.0 / (s.elastic_compliance[i] + w.elastic_compliance()),
                         1.0 / (s.shear_compliance[i] + w.shear_compliance()), r, std::sqrt(s.mass[i])};
  const ContactLaw law{w.friction, settings.damping_factor, settings.limit_force};
  TangentialHistory xi{c.shear_x[k], c.shear_y[k], c.shear_z[k]};
  const auto f = physics::evaluate_hertz_mindlin(g, pair, law, xi, dt);
  c.shear_x[k] = xi.x, c.shear_y[k] = xi.y, c.shear_z[k] = xi.z;
  c.normal_force[k] = f.normal;
  c.overlap[k] = g.overlap;
  c.force_x[k] = f.normal * g.nx + f.tx;
  c.force_y[k] = f.normal * g.ny + f.ty;
  c.force_z[k] = f.normal * g.nz + f.tz;
  c.arm_x[k] = g.ny * f.tz - g.nz * f.ty;
  c.arm_y[k] = g.nz * f.tx - g.nx * f.tz;
  c.arm_z[k] = g.nx * f.ty - g.ny * f.tx;
  if (rolling) {
    const auto m = physics::rolling_resistance_torque(settings.rolling_friction, r, f.normal, s.wx[i], s.wy[i], s.wz[i]);
    c.roll_x[k] = m.x, c.roll_y[k] = m.y, c.roll_z[k] = m.z;
  }
}

// Wall loads: a serial sum in contact order (few thousand terms), identical for any thread count.
void sum_wall_loads(const std::vector<PlaneWall>& walls, const WallContacts& c, std::vector<WallLoad>& loads) {
  loads.assign(walls.size(), WallLoad{});
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.normal_force[k] == 0.0 && c.force_x[k] == 0.0) continue;
    WallLoad& load = loads[c.wall[k]];
    const Vec3& n = walls[c.wall[k]].normal;
    const double along = c.force_x[k] * n.x + c.force_y[k] * n.y + c.force_z[k] * n.z;
    load.normal += along;  // the bed pushes the wall with minus the force the wall exerts
    load.tangential_x -= c.force_x[k] - along * n.x;
    load.tangential_y -= c.force_y[k] - along * n.y;
    load.tangential_z -= c.force_z[k] - along * n.z;
    ++load.contacts;
  }
}

}  // namespace

void compute_wall_forces(const ParticleStore& s, const std::vector<PlaneWall>& walls, const ForceSettings& settings,
                         double dt, WallContacts& c, std::vector<WallLoad>& loads) {
  const bool rolling = settings.rolling_friction > 0.0 && !c.roll_x.empty();
  const auto count = static_cast<std::ptrdiff_t>(c.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t kk = 0; kk < count; ++kk) wall_contact(static_cast<std::size_t>(kk), s, walls, settings, dt, rolling, c);
  sum_wall_loads(walls, c, loads);
}

namespace {

// Pebble p's force and torque: gravity, its pair terms in increasing pair index (first the pairs
// whose second it owns, through its gather list: those lie in earlier pebbles' runs; then its own
// run as first), its wall contacts; then, when half > 0, the second half kick of velocity Verlet
// (as dem::kick).
PEBBLEDEM_ALWAYS_INLINE void gather_one(std::size_t p, ParticleStore& s, const PairContacts& pairs, const std::uint32_t* first_start,
                                        const WallContacts& walls, const ForceSettings& settings, bool pair_rolling,
                                        bool wall_rolling, double half) {
  const double r = s.radius[p];
  const double* __restrict pfx = pairs.force_x.data();
  const double* __restrict pfy = pairs.force_y.data();
  const double* __restrict pfz = pairs.force_z.data();
  const double* __restrict pov = pairs.overlap.data();
  const double* __restrict pax = pairs.arm_x.data();
  const double* __restrict pay = pairs.arm_y.data();
  const double* __restrict paz = pairs.arm_z.data();
  double fx = 0, fy = 0, fz = s.mass[p] * settings.gravity_z;
  double tx = 0, ty = 0, tz = 0;
  // Torque -(r - delta/2) (n x F_t) on both pebbles: n and F_t both flip for the second one.
  for (std::uint32_t e = pairs.gather_start[p]; e < pairs.gather_start[p + 1]; ++e) {
    const std::size_t k = pairs.gather_index[e];
    fx -= pfx[k], fy -= pfy[k], fz -= pfz[k];  // the second pebble feels the opposite force
    const double arm = r - 0.5 * pov[k];
    tx -= arm * pax[k], ty -= arm * pay[k], tz -= arm * paz[k];
    if (pair_rolling) tx -= pairs.roll_x[k], ty -= pairs.roll_y[k], tz -= pairs.roll_z[k];
  }
  for (std::size_t k = first_start[p]; k < first_start[p + 1]; ++k) {
    fx += pfx[k], fy += pfy[k], fz += pfz[k];
    const double arm = r - 0.5 * pov[k];
    tx -= arm * pax[k], ty -= arm * pay[k], tz -= arm * paz[k];
    if (pair_rolling) tx += pairs.roll_x[k], ty += pairs.roll_y[k], tz += pairs.roll_z[k];
  }
  for (std::uint32_t e = walls.gather_start[p]; e < walls.gather_start[p + 1]; ++e) {
    const std::size_t k = walls.gather_index[e];
    fx += walls.force_x[k], fy += walls.force_y[k], fz += walls.force_z[k];
    const double arm = r - 0.5 * walls.overlap[k];
    tx -= arm * walls.arm_x[k], ty -= arm * walls.arm_y[k], tz -= arm * walls.arm_z[k];
    if (wall_rolling) tx += walls.roll_x[k], ty += walls.roll_y[k], tz += walls.roll_z[k];
  }
  s.fx[p] = fx, s.fy[p] = fy, s.fz[p] = fz;
  s.tx[p] = tx, s.ty[p] = ty, s.tz[p] = tz;
  if (half > 0.0) {
    const double im = s.inv_mass[p], ii = s.inv_inertia[p];
    s.vx[p] += half * fx * im, s.vy[p] += half * fy * im, s.vz[p] += half * fz * im;
    s.wx[p] += half * tx * ii, s.wy[p] += half * ty * ii, s.wz[p] += half * tz * ii;
  }
}

void first_runs(const PairContacts& pairs, std::size_t n, std::vector<std::uint32_t>& start) {
  start.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs.size(); ++k) ++start[pairs.first[k] + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
}

}  // namespace

void gather_forces(ParticleStore& s, const PairContacts& pairs, const WallContacts& walls, const ForceSettings& settings) {
  const bool pair_rolling = !pairs.roll_x.empty(), wall_rolling = !walls.roll_x.empty();
  std::vector<std::uint32_t> first_start;
  first_runs(pairs, s.size(), first_start);
  const auto n = static_cast<std::ptrdiff_t>(s.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t p = 0; p < n; ++p)
    gather_one(static_cast<std::size_t>(p), s, pairs, first_start.data(), walls, settings, pair_rolling, wall_rolling, 0.0);
}

void evaluate_forces(ParticleStore& s, const Domain& domain, const std::vector<ImageOffset>* refresh_offsets,
                     const std::vector<PlaneWall>& walls, const ForceSettings& settings, double dt, PairContacts& c,
                     const PairConstants& constants, WallContacts& wc, std::vector<WallLoad>& loads, double kick_dt,
                     ForcePhaseTimes& times) {
  const ContactLaw law{settings.friction, settings.damping_factor, settings.limit_force};
  const bool wall_rolling = settings.rolling_friction > 0.0 && !wc.roll_x.empty();
  const std::size_t count = c.size(), wall_count = wc.size();
  constexpr std::size_t kBlock = 2048;  // pairs per kernel task
  const std::size_t blocks = (count + kBlock - 1) / kBlock;
  const std::size_t n = s.size();
  const bool pair_rolling = !c.roll_x.empty(), gather_wall_rolling = !wc.roll_x.empty();
  double t0 = omp_get_wtime(), t1 = t0, t2 = t0;
#pragma omp parallel
  {
    if (refresh_offsets) refresh_ghosts_shared(s, domain, *refresh_offsets);  // ends with a barrier
#pragma omp master
    t1 = omp_get_wtime();
    // Kernel tasks go to whichever thread is free (a thread of a loaded machine that has lost its
    // core holds up no one); a contact's result does not depend on who computes it.
#pragma omp for schedule(dynamic, 1) nowait
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::size_t begin = b * kBlock, end = std::min(count, (b + 1) * kBlock);
      pair_kernel(begin, end, s, law, dt, c, constants);
      rolling_torques(begin, end, s, settings, c);
    }
#pragma omp for schedule(dynamic, 256)
    for (std::size_t k = 0; k < wall_count; ++k) wall_contact(k, s, walls, settings, dt, wall_rolling, wc);
    // Every contact is evaluated (the loop's barrier). The sums, and the wall loads beside them.
#pragma omp master
    t2 = omp_get_wtime();
#pragma omp single nowait
    sum_wall_loads(walls, wc, loads);
    // Each pebble's sum in its fixed gather order, and the second half kick with it.
#pragma omp for schedule(dynamic, 512)
    for (std::size_t p = 0; p < n; ++p)
      gather_one(p, s, c, constants.first_start.data(), wc, settings, pair_rolling, gather_wall_rolling, 0.5 * kick_dt);
  }
  const double t3 = omp_get_wtime();
  times.ghosts_s += t1 - t0, times.contacts_s += t2 - t1, times.sums_s += t3 - t2;
}

}  // namespace pebbledem::dem
