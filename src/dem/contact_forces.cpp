#include "dem/contact_forces.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "common/vector_capacity.h"
#include "dem/contact_results.h"
#include "dem/pair_normal_force.h"
#include "dem/integrator.h"
#include "dem/kinematics_staging.h"
#include "dem/simd.h"
#include "dem/wall_forces.h"

namespace pebbledem::dem {
using physics::ContactGeometry;
using physics::ContactLaw;
using physics::ContactPair;
using physics::TangentialHistory;

namespace {

// The pebble-pebble kernel on pairs [begin, end): branch-free (apart pairs run the same arithmetic
// with zero overlap and are masked to exact zeros), over flat arrays, so that it vectorises.
//
// Its inputs per pair, the two pebbles' positions, radii, velocities and spins, come from an input
// policy: SoAInput reads the store's arrays through the pair's indices (one scalar load per value
// and lane: the compiler emulates the gathers); StagedInput reads a block of them that
// stage_kinematics has laid out contiguously (from the interleaved copy, four values of a pebble per
// load and a transpose). Both give the kernel the same values, so the same bits.
// In the copy's order (KinematicsCopy), with each pebble's compliances for E* and G*.
struct Kin {
  double x, y, z, r, vx, vy, vz, elastic_compliance, wx, wy, wz, shear_compliance;
};
struct SoAInput {
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict z;
  const double* __restrict radius;
  const double* __restrict vx;
  const double* __restrict vy;
  const double* __restrict vz;
  const double* __restrict wx;
  const double* __restrict wy;
  const double* __restrict wz;
  const double* __restrict elastic;
  const double* __restrict shear;
  const std::uint32_t* __restrict first;
  const std::uint32_t* __restrict second;
  explicit SoAInput(const ParticleStore& s, const PairContacts& c)
      : x(s.x.data()), y(s.y.data()), z(s.z.data()), radius(s.radius.data()), vx(s.vx.data()), vy(s.vy.data()),
        vz(s.vz.data()), wx(s.wx.data()), wy(s.wy.data()), wz(s.wz.data()), elastic(s.elastic_compliance.data()),
        shear(s.shear_compliance.data()), first(c.first.data()), second(c.second.data()) {}
  PEBBLEDEM_ALWAYS_INLINE std::size_t index_i(std::size_t k) const { return first[k]; }
  PEBBLEDEM_ALWAYS_INLINE std::size_t index_j(std::size_t k) const { return second[k]; }
  PEBBLEDEM_ALWAYS_INLINE Kin at(std::size_t p) const {
    return {x[p], y[p], z[p], radius[p], vx[p], vy[p], vz[p], elastic[p], wx[p], wy[p], wz[p], shear[p]};
  }
  PEBBLEDEM_ALWAYS_INLINE Kin i(std::size_t k) const { return at(first[k]); }
  PEBBLEDEM_ALWAYS_INLINE Kin j(std::size_t k) const { return at(second[k]); }
};

// Staged blocks of kStage pairs (dem/kinematics_staging.h). The seconds' copies are prefetched
// (kPrefetchStage pairs ahead) once the copy outgrows L2 (1 MB here: 8,000 pebbles fill 0.77 MB,
// 64,000 fill 6.1 MB); inside L2 it would only cost instructions.
constexpr std::size_t kPrefetchStageAboveBytes = std::size_t{2} << 20;
struct StagedInput {
  const double* __restrict in;  // 2 * kStagedValues * kStage
  std::size_t base;             // pair index of the block's first pair
  PEBBLEDEM_ALWAYS_INLINE std::size_t index_i(std::size_t) const { return 0; }
  PEBBLEDEM_ALWAYS_INLINE std::size_t index_j(std::size_t) const { return 0; }
  PEBBLEDEM_ALWAYS_INLINE Kin side(std::size_t k, std::size_t offset) const {
    const double* __restrict a = in + offset * kStage + (k - base);
    return {a[0],          a[kStage],     a[2 * kStage], a[3 * kStage], a[4 * kStage],  a[5 * kStage],
            a[6 * kStage], a[7 * kStage], a[8 * kStage], a[9 * kStage], a[10 * kStage], a[11 * kStage]};
  }
  PEBBLEDEM_ALWAYS_INLINE Kin i(std::size_t k) const { return side(k, 0); }
  PEBBLEDEM_ALWAYS_INLINE Kin j(std::size_t k) const { return side(k, kStagedValues); }
};

// Material terms of pair k. E* and G* are mixed from the two pebbles' compliances, which come with
// their kinematics (16 B a pair less to store and to stream than precomputed values, for two
// divisions); R* from the radii; sqrt(m*) mixed from the masses, or taken from PairConstants.
PEBBLEDEM_ALWAYS_INLINE double reduced_mass_root(double mi, double mj) { return std::sqrt(mi * mj / (mi + mj)); }
PEBBLEDEM_ALWAYS_INLINE ContactPair mix_pair(const Kin& a, const Kin& b, double sqrt_m_star) {
  return {1.0 / (a.elastic_compliance + b.elastic_compliance), 1.0 / (a.shear_compliance + b.shear_compliance),
          a.r * b.r / (a.r + b.r), sqrt_m_star};
}
struct MixOnTheFly {
  const double* __restrict mass;
  PEBBLEDEM_ALWAYS_INLINE ContactPair operator()(std::size_t /*k*/, std::size_t i, std::size_t j, const Kin& a,
                                                 const Kin& b) const {
    return mix_pair(a, b, reduced_mass_root(mass[i], mass[j]));
  }
};
struct Precomputed {
  const double* __restrict sqrt_m_star;
  PEBBLEDEM_ALWAYS_INLINE ContactPair operator()(std::size_t k, std::size_t, std::size_t, const Kin& a, const Kin& b) const {
    return mix_pair(a, b, sqrt_m_star[k]);
  }
};

template <class In, class Mix>
PEBBLEDEM_ALWAYS_INLINE void pair_kernel_body(std::size_t begin, std::size_t end, const In in, const ContactLaw law, double dt,
                                              PairContacts& c, const Mix mix) {
  const PairResults out = PairResults::of(c);
#pragma omp simd
  for (std::size_t k = begin; k < end; ++k) {
    const Kin a = in.i(k), b = in.j(k);
    const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double reach = a.r + b.r;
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
    const double c_i = a.r - 0.5 * g.overlap, c_j = b.r - 0.5 * g.overlap;
    const double arm_x = c_i * a.wx + c_j * b.wx;
    const double arm_y = c_i * a.wy + c_j * b.wy;
    const double arm_z = c_i * a.wz + c_j * b.wz;
    g.vx = a.vx - b.vx + (g.ny * arm_z - g.nz * arm_y);
    g.vy = a.vy - b.vy + (g.nz * arm_x - g.nx * arm_z);
    g.vz = a.vz - b.vz + (g.nx * arm_y - g.ny * arm_x);
    const ContactPair pair = mix(k, in.index_i(k), in.index_j(k), a, b);
    TangentialHistory xi{out.sx[k], out.sy[k], out.sz[k]};
    const auto f = physics::evaluate_hertz_mindlin(g, pair, law, xi, dt);
    out.store(k, touching, g, xi, f);
  }
}

PEBBLEDEM_SIMD_CLONES
void pair_kernel(std::size_t begin, std::size_t end, const ParticleStore& s, const ContactLaw law, double dt,
                 PairContacts& c) {
  pair_kernel_body(begin, end, SoAInput(s, c), law, dt, c, MixOnTheFly{s.mass.data()});
}

PEBBLEDEM_SIMD_CLONES
void pair_kernel_staged(std::size_t begin, std::size_t end, const double* staged, const ContactLaw law, double dt,
                        PairContacts& c, const PairConstants& m) {
  pair_kernel_body(begin, end, StagedInput{staged, begin}, law, dt, c, Precomputed{m.sqrt_m_star.data()});
}

// The engine's kernel on pairs [begin, end): blocks of kStage pairs staged, then computed.
void pair_kernel(std::size_t begin, std::size_t end, const double* kin, const ContactLaw law, double dt, PairContacts& c,
                 const PairConstants& m, std::size_t prefetch_limit) {
  alignas(64) double staged[2 * kStagedValues * kStage];
  for (std::size_t b = begin; b < end; b += kStage) {
    const std::size_t e = std::min(end, b + kStage);
    stage_pairs(kin, c.first.data(), c.second.data(), b, e, staged, prefetch_limit);
    pair_kernel_staged(b, e, staged, law, dt, c, m);
  }
}

void rolling_torques(std::size_t begin, std::size_t end, const ParticleStore& s, const ForceSettings& settings,
                     PairContacts& c);
void first_runs(const PairContacts& pairs, std::size_t n, std::vector<std::uint32_t>& start);

}  // namespace

void PairConstants::compute(const ParticleStore& s, const PairContacts& pairs) {
  const std::size_t count = pairs.size();
  resize_with_headroom(sqrt_m_star, count);
  const auto n = static_cast<std::ptrdiff_t>(count);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t kk = 0; kk < n; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    sqrt_m_star[k] = reduced_mass_root(s.mass[pairs.first[k]], s.mass[pairs.second[k]]);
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
  std::vector<double> storage;
  double* kin = KinematicsCopy::aligned(storage, s.extended_size());
#pragma omp parallel
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t m = s.extended_size();
    fill_kinematics(s, m * t / nt, m * (t + 1) / nt, kin);
#pragma omp barrier
    pair_kernel(count * t / nt, count * (t + 1) / nt, kin, law, dt, c, constants, 0);
  }
  if (settings.rolling_friction > 0.0 && !c.roll_x.empty()) {
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < count; b += 2048) rolling_torques(b, std::min(count, b + 2048), s, settings, c);
  }
}


namespace {
// Rolling resistance (off by default) from the normal forces just computed for pairs
// [begin, end) (F . n at the positions they were computed at: pair_normal_force); apart pairs
// have F_n = 0 and so no torque.
void rolling_torques(std::size_t begin, std::size_t end, const ParticleStore& s, const ForceSettings& settings,
                     PairContacts& c) {
  if (!(settings.rolling_friction > 0.0) || c.roll_x.empty()) return;
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t i = c.first[k], j = c.second[k];
    if (!pair_touching(c, k)) {
      c.roll_x[k] = c.roll_y[k] = c.roll_z[k] = 0.0;
      continue;
    }
    const double R_star = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
    const auto m = physics::rolling_resistance_torque(settings.rolling_friction, R_star, pair_normal_force(s, c, k), s.wx[i] - s.wx[j],
                                                      s.wy[i] - s.wy[j], s.wz[i] - s.wz[j]);
    c.roll_x[k] = m.x, c.roll_y[k] = m.y, c.roll_z[k] = m.z;
  }
}
}  // namespace

namespace {

// The sums' slowest loads are those of the pairs a pebble is second of (through its gather list):
// they sit in their firsts' runs, spread over the list. Once the results outgrow the caches these
// loads wait on memory, and a prefetch a few pebbles ahead hides that: bed A.1 tiled 2 x 4 (64,000
// pebbles, 12.6 MB of these results) ran 1.10x faster, 8 x 8 (512,000) 1.13-1.38x. Inside the
// caches the prefetches only cost instructions (8,000 pebbles, 1.6 MB: 0.78x), hence the
// threshold between the two (docs/performance-levers.md, "Levers measured in session 8").
constexpr std::size_t kGatheredBytesPerPair = 7 * sizeof(double);  // force, overlap, arm: what gather_one reads
constexpr std::size_t kPrefetchAboveBytes = std::size_t{8} << 20;
constexpr std::size_t kPrefetchAhead = 6;  // pebbles
// Pebbles summed before the look-ahead's kicks and drift take them (NextDrift): 18 arrays of 64
// doubles, 9 KB, stay in L1 between the two. Out of cache (where the gathered results are
// prefetched) a block of 256: the sums' streams and the drift's then take turns every 32 lines
// of each array instead of every 8, which DRAM feeds better (bed A.1 on 1 x 64 tiles, 512,000
// pebbles: 1.048; 8,000 pebbles would lose 2.5 %: docs/performance-levers.md, session 16).
constexpr std::size_t kDriftBlock = 64;
constexpr std::size_t kDriftBlockOutOfCache = 256;

PEBBLEDEM_ALWAYS_INLINE void prefetch_gathered(const PairContacts& pairs, std::size_t p) {
  for (std::uint32_t e = pairs.gather_start[p]; e < pairs.gather_start[p + 1]; ++e) {
    const std::size_t k = pairs.gather_index[e];
    __builtin_prefetch(&pairs.force_x[k]), __builtin_prefetch(&pairs.force_y[k]), __builtin_prefetch(&pairs.force_z[k]);
    __builtin_prefetch(&pairs.overlap[k]);
    __builtin_prefetch(&pairs.arm_x[k]), __builtin_prefetch(&pairs.arm_y[k]), __builtin_prefetch(&pairs.arm_z[k]);
  }
}

// Pebble p's force and torque: gravity, its pair terms (first the pairs whose second it owns,
// through its gather list: the partners below it along the orientation axis, by id; then its own
// run as first, the partners above, by id; dem/gather_table.h), its wall contacts; written to
// `to` at `slot` (the store's F and T at p, or the look-ahead's block); then, when half > 0, the
// second half kick of velocity Verlet (as dem::kick).
PEBBLEDEM_ALWAYS_INLINE void gather_one(std::size_t p, ParticleStore& s, const PairContacts& pairs, const std::uint32_t* first_start,
                                        const WallContacts& walls, const ForceSettings& settings, bool pair_rolling,
                                        bool wall_rolling, double half, const PebbleLoads& to, std::size_t slot) {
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
    PEBBLEDEM_NOT_VECTORISED(k);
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
  if (settings.local_damping > 0.0) {
    const double a = settings.local_damping;
    const auto damped = [a](double f, double v) { return f - a * std::fabs(f) * static_cast<double>((v > 0.0) - (v < 0.0)); };
    fx = damped(fx, s.vx[p]), fy = damped(fy, s.vy[p]), fz = damped(fz, s.vz[p]);
    tx = damped(tx, s.wx[p]), ty = damped(ty, s.wy[p]), tz = damped(tz, s.wz[p]);
  }
  to.fx[slot] = fx, to.fy[slot] = fy, to.fz[slot] = fz;
  to.tx[slot] = tx, to.ty[slot] = ty, to.tz[slot] = tz;
  if (half > 0.0) {
    const double im = inverse_mass(s.mass[p]), ii = inverse_inertia(s.mass[p], s.radius[p]);
    s.vx[p] += half * fx * im, s.vy[p] += half * fy * im, s.vz[p] += half * fz * im;
    s.wx[p] += half * tx * ii, s.wy[p] += half * ty * ii, s.wz[p] += half * tz * ii;
  }
}

void first_runs(const PairContacts& pairs, std::size_t n, std::vector<std::uint32_t>& start) {
  start.assign(n + 1, 0);
  // Pairs whose first is a halo copy of another rank's pebble (dem/gather_table.h) come last and
  // have no run: that rank sums them.
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (pairs.first[k] < n) ++start[pairs.first[k] + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
}

}  // namespace

void gather_forces(ParticleStore& s, const PairContacts& pairs, const WallContacts& walls, const ForceSettings& settings) {
  const bool pair_rolling = !pairs.roll_x.empty(), wall_rolling = !walls.roll_x.empty();
  std::vector<std::uint32_t> first_start;
  first_runs(pairs, s.size(), first_start);
  const auto n = static_cast<std::ptrdiff_t>(s.size());
  const PebbleLoads to = PebbleLoads::of(s);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t p = 0; p < n; ++p) {
    const auto q = static_cast<std::size_t>(p);
    gather_one(q, s, pairs, first_start.data(), walls, settings, pair_rolling, wall_rolling, 0.0, to, q);
  }
}

void fill_kinematics_range(const ParticleStore& s, std::size_t begin, std::size_t end, double* kin) {
  fill_kinematics(s, begin, end, kin);
}

void fill_kinematics_entries(const ParticleStore& s, const std::uint32_t* entries, std::size_t count, double* kin) {
  for (std::size_t e = 0; e < count; ++e) fill_kinematics_scalar(s, entries[e], entries[e] + 1, kin);
}

void pair_forces_range(std::size_t begin, std::size_t end, const ParticleStore& s, const double* kin, const ForceSettings& settings,
                       double dt, PairContacts& c, const PairConstants& constants, std::size_t prefetch_limit) {
  constexpr std::size_t kBlock = 2048;  // pairs per kernel call
  const ContactLaw law{settings.friction, settings.damping_factor, settings.limit_force};
  for (std::size_t b = begin; b < end; b += kBlock) {
    const std::size_t e = std::min(end, b + kBlock);
    pair_kernel(b, e, kin, law, dt, c, constants, prefetch_limit);
    rolling_torques(b, e, s, settings, c);
  }
}

double sum_forces_range(std::size_t p0, std::size_t p1, ParticleStore& s, const PairContacts& c, const WallContacts& wc,
                        const PairConstants& constants, const ForceSettings& settings, double kick_dt, const NextDrift* next,
                        bool out_of_cache, double& check, double* max_accel2) {
  // The largest |F|^2 / m^2 of pebbles [from, to) whose forces are at `f` from index `at`.
  const auto track_accel = [&](const PebbleLoads& f, std::size_t from, std::size_t to, std::size_t at) {
    if (!max_accel2) return;
    double a2 = *max_accel2;
    for (std::size_t p = from; p < to; ++p) {
      const double im = inverse_mass(s.mass[p]);
      const std::size_t q = p - at;
      a2 = std::max(a2, (f.fx[q] * f.fx[q] + f.fy[q] * f.fy[q] + f.fz[q] * f.fz[q]) * (im * im));
    }
    *max_accel2 = a2;
  };
  const bool pair_rolling = !c.roll_x.empty(), wall_rolling = !wc.roll_x.empty();
  const std::uint32_t* first_start = constants.first_start.data();
  const std::size_t ahead = out_of_cache ? kPrefetchAhead : 0;
  if (!next) {
    const PebbleLoads to = PebbleLoads::of(s);
    for (std::size_t p = p0; p < p1; ++p) {
      if (ahead && p + ahead < p1) prefetch_gathered(c, p + ahead);
      gather_one(p, s, c, first_start, wc, settings, pair_rolling, wall_rolling, 0.5 * kick_dt, to, p);
      check += (s.fx[p] + s.fy[p] + s.fz[p]) + (s.vx[p] + s.vy[p] + s.vz[p]);
    }
    track_accel(to, p0, p1, 0);
    return 0.0;
  }
  // With the look-ahead: the kicks and the drift a block at a time, vectorised, right after the
  // block's sums (its pebbles' 18 arrays in L1 or L2, where a pass of its own streamed them).
  // The block's forces and torques stay in the block: nothing reads the store's before the next
  // evaluation rewrites them (Simulation::step: only step() may follow a look-ahead), so they are
  // not stored (6 arrays a pebble the sums need not stream out).
  alignas(64) double block[6 * kDriftBlockOutOfCache];
  const std::size_t pebbles = ahead ? kDriftBlockOutOfCache : kDriftBlock;
  const PebbleLoads to{block, block + pebbles, block + 2 * pebbles, block + 3 * pebbles, block + 4 * pebbles, block + 5 * pebbles};
  double max_d2 = 0;
  for (std::size_t b = p0; b < p1; b += pebbles) {
    const std::size_t e = std::min(p1, b + pebbles);
    for (std::size_t p = b; p < e; ++p) {
      if (ahead && p + ahead < p1) prefetch_gathered(c, p + ahead);
      gather_one(p, s, c, first_start, wc, settings, pair_rolling, wall_rolling, 0.0, to, p - b);
    }
    track_accel(to, b, e, b);
    max_d2 = kick_then_kick_drift(b, e, s, to, 0.5 * kick_dt, next->dt, next->x0, next->y0, next->z0, max_d2, check);
  }
  return max_d2;
}

bool evaluate_forces(ParticleStore& s, const Domain& domain, const std::vector<ImageOffset>* refresh_offsets,
                     const std::vector<PlaneWall>& walls, const ForceSettings& settings, double dt, PairContacts& c,
                     PairConstants& constants, WallContacts& wc, double kick_dt, ForcePhaseTimes& times, NextDrift* next) {
  const std::size_t count = c.size(), wall_count = wc.size();
  const std::size_t n = s.size();
  const std::size_t m = s.extended_size();
  double* kin = KinematicsCopy::aligned(constants.kinematics, m);
  fill_wall_terms(walls, constants.wall_terms);
  double t0 = omp_get_wtime(), t_copy = t0, t2 = t0;
  double check = 0;  // inf or NaN in any force or velocity makes it non-finite, in any order
  const std::uint32_t* first_start = constants.first_start.data();
#pragma omp parallel
  {
    // Every thread works on one share of the pebbles, [p0, p1), throughout (as kick_drift does):
    // it refreshes its share of the periodic copies, writes the kinematics copy of its pebbles and
    // of those copies, computes its pebbles' pairs as first (a contiguous run of the list sorted
    // by first; pairs whose first is another rank's halo copy go to the last thread) and their
    // wall contacts, and sums its pebbles' forces. So a thread reads what it wrote itself, from
    // its own cache, but for the partners across the share boundary (4.6 % of the pairs of the
    // 8,000-pebble bed on 2 threads). (A split of the pairs by count and of the copy by entry put
    // 500-900 pebbles' copies on the other core, read at random by the staging.) A contact's
    // result does not depend on who computes it, nor a pebble's sum.
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t p0 = n * t / nt, p1 = n * (t + 1) / nt, ghosts = m - n;
    const std::size_t g0 = ghosts * t / nt, g1 = ghosts * (t + 1) / nt;
    if (refresh_offsets) refresh_ghost_range(s, domain, *refresh_offsets, g0, g1);
#pragma omp master
    t_copy = omp_get_wtime();
    // The interleaved copy of the kinematics for the kernel, refreshed at every evaluation (so
    // that nothing that moves pebbles between steps can leave it stale).
    fill_kinematics(s, p0, p1, kin);
    fill_kinematics(s, n + g0, n + g1, kin);
#pragma omp barrier
    {
      const std::size_t pairs_end = t + 1 == nt ? count : first_start[p1];
      const std::size_t prefetch_limit = m * 12 * sizeof(double) > kPrefetchStageAboveBytes ? pairs_end : 0;
      pair_forces_range(first_start[p0], pairs_end, s, kin, settings, dt, c, constants, prefetch_limit);
    }
    {
      // Its pebbles' wall contacts: the list is grouped by pebble (NeighborSearch::build_wall_contacts),
      // so they are the run gather_start gives; the last thread takes whatever is left.
      const bool by_pebble = wc.gather_start.size() == n + 1;
      const std::size_t walls_begin = by_pebble ? wc.gather_start[p0] : wall_count * t / nt;
      const std::size_t walls_end = t + 1 == nt ? wall_count : by_pebble ? wc.gather_start[p1] : wall_count * (t + 1) / nt;
      compute_wall_contacts(walls_begin, walls_end, s, walls, constants.wall_terms, settings, dt, wc);
    }
#pragma omp barrier
    // Every contact is evaluated. The sums. (The wall loads are summed exactly once the pebbles'
    // sums are done: Simulation::compute_forces.)
#pragma omp master
    t2 = omp_get_wtime();
    // Each pebble's sum in its fixed gather order, and the second half kick with it.
    double local_check = 0;
    const bool out_of_cache = count * kGatheredBytesPerPair > kPrefetchAboveBytes;
    const double max_d2 = sum_forces_range(p0, p1, s, c, wc, constants, settings, kick_dt, next, out_of_cache, local_check);
    if (next) {
#pragma omp critical(pebbledem_next_drift)
      next->max_displacement2 = std::max(next->max_displacement2, max_d2);  // exact: any order
    }
#pragma omp atomic
    check += local_check;
  }
  const double t3 = omp_get_wtime();
  // The periodic images' refresh is neighbour work; the kinematics copy is the kernel's input.
  times.ghosts_s += t_copy - t0, times.contacts_s += t2 - t_copy, times.sums_s += t3 - t2;
  return std::isfinite(check);
}

}  // namespace pebbledem::dem
