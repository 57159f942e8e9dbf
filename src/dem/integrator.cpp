#include "dem/integrator.h"

#include <omp.h>

#include <algorithm>
#include <cstddef>

#include "dem/simd.h"

namespace pebbledem::dem {

// Each loop runs over plain arrays through restrict pointers of its own, so that it vectorises (the
// store's vectors could alias as far as the compiler knows; GCC does not carry restrict through a
// struct of pointers, hence the repeated lists). The maximum is exact, so its order does not
// matter; the updates are the same expressions per pebble in vector and scalar code.
namespace {

PEBBLEDEM_SIMD_CLONES
double kick_drift_range(std::size_t begin, std::size_t end, ParticleStore& s, double dt, const double* __restrict x0,
                        const double* __restrict y0, const double* __restrict z0, double max_d2) {
  const double half = 0.5 * dt;
  double* __restrict x = s.x.data();
  double* __restrict y = s.y.data();
  double* __restrict z = s.z.data();
  double* __restrict vx = s.vx.data();
  double* __restrict vy = s.vy.data();
  double* __restrict vz = s.vz.data();
  double* __restrict wx = s.wx.data();
  double* __restrict wy = s.wy.data();
  double* __restrict wz = s.wz.data();
  const double* __restrict fx = s.fx.data();
  const double* __restrict fy = s.fy.data();
  const double* __restrict fz = s.fz.data();
  const double* __restrict tx = s.tx.data();
  const double* __restrict ty = s.ty.data();
  const double* __restrict tz = s.tz.data();
  const double* __restrict mass = s.mass.data();
  const double* __restrict radius = s.radius.data();
#pragma omp simd reduction(max : max_d2)
  for (std::size_t p = begin; p < end; ++p) {
    const double im = inverse_mass(mass[p]), ii = inverse_inertia(mass[p], radius[p]);
    const double ux = vx[p] + half * fx[p] * im, uy = vy[p] + half * fy[p] * im, uz = vz[p] + half * fz[p] * im;
    vx[p] = ux, vy[p] = uy, vz[p] = uz;
    wx[p] += half * tx[p] * ii, wy[p] += half * ty[p] * ii, wz[p] += half * tz[p] * ii;
    const double px = x[p] + dt * ux, py = y[p] + dt * uy, pz = z[p] + dt * uz;
    x[p] = px, y[p] = py, z[p] = pz;
    const double dx = px - x0[p], dy = py - y0[p], dz = pz - z0[p];
    max_d2 = std::max(max_d2, dx * dx + dy * dy + dz * dz);
  }
  return max_d2;
}

PEBBLEDEM_SIMD_CLONES
void kick_range(std::size_t begin, std::size_t end, ParticleStore& s, double dt) {
  const double half = 0.5 * dt;
  double* __restrict vx = s.vx.data();
  double* __restrict vy = s.vy.data();
  double* __restrict vz = s.vz.data();
  double* __restrict wx = s.wx.data();
  double* __restrict wy = s.wy.data();
  double* __restrict wz = s.wz.data();
  const double* __restrict fx = s.fx.data();
  const double* __restrict fy = s.fy.data();
  const double* __restrict fz = s.fz.data();
  const double* __restrict tx = s.tx.data();
  const double* __restrict ty = s.ty.data();
  const double* __restrict tz = s.tz.data();
  const double* __restrict mass = s.mass.data();
  const double* __restrict radius = s.radius.data();
#pragma omp simd
  for (std::size_t p = begin; p < end; ++p) {
    const double im = inverse_mass(mass[p]), ii = inverse_inertia(mass[p], radius[p]);
    vx[p] += half * fx[p] * im, vy[p] += half * fy[p] * im, vz[p] += half * fz[p] * im;
    wx[p] += half * tx[p] * ii, wy[p] += half * ty[p] * ii, wz[p] += half * tz[p] * ii;
  }
}

// Every array from `begin` on (the loads' block starts there), so that p counts from 0.
PEBBLEDEM_SIMD_CLONES
double kick_then_kick_drift_range(std::size_t begin, std::size_t end, ParticleStore& s, const PebbleLoads& loads,
                                  double kick_half_dt, double dt, const double* __restrict x0_all,
                                  const double* __restrict y0_all, const double* __restrict z0_all, double max_d2,
                                  double& check_out) {
  const double half = 0.5 * dt;
  double* __restrict x = s.x.data() + begin;
  double* __restrict y = s.y.data() + begin;
  double* __restrict z = s.z.data() + begin;
  double* __restrict vx = s.vx.data() + begin;
  double* __restrict vy = s.vy.data() + begin;
  double* __restrict vz = s.vz.data() + begin;
  double* __restrict wx = s.wx.data() + begin;
  double* __restrict wy = s.wy.data() + begin;
  double* __restrict wz = s.wz.data() + begin;
  const double* __restrict fx = loads.fx;
  const double* __restrict fy = loads.fy;
  const double* __restrict fz = loads.fz;
  const double* __restrict tx = loads.tx;
  const double* __restrict ty = loads.ty;
  const double* __restrict tz = loads.tz;
  const double* __restrict mass = s.mass.data() + begin;
  const double* __restrict radius = s.radius.data() + begin;
  const double* __restrict x0 = x0_all + begin;
  const double* __restrict y0 = y0_all + begin;
  const double* __restrict z0 = z0_all + begin;
  const std::size_t n = end - begin;
  double check = 0;
#pragma omp simd reduction(max : max_d2) reduction(+ : check)
  for (std::size_t p = 0; p < n; ++p) {
    const double im = inverse_mass(mass[p]), ii = inverse_inertia(mass[p], radius[p]);
    // This step's second half kick (kick_range) ...
    const double vx1 = vx[p] + kick_half_dt * fx[p] * im, vy1 = vy[p] + kick_half_dt * fy[p] * im;
    const double vz1 = vz[p] + kick_half_dt * fz[p] * im;
    const double wx1 = wx[p] + kick_half_dt * tx[p] * ii, wy1 = wy[p] + kick_half_dt * ty[p] * ii;
    const double wz1 = wz[p] + kick_half_dt * tz[p] * ii;
    check += (fx[p] + fy[p] + fz[p]) + (vx1 + vy1 + vz1);
    // ... and the next one's first half kick and drift (kick_drift_range).
    const double ux = vx1 + half * fx[p] * im, uy = vy1 + half * fy[p] * im, uz = vz1 + half * fz[p] * im;
    vx[p] = ux, vy[p] = uy, vz[p] = uz;
    wx[p] = wx1 + half * tx[p] * ii, wy[p] = wy1 + half * ty[p] * ii, wz[p] = wz1 + half * tz[p] * ii;
    const double px = x[p] + dt * ux, py = y[p] + dt * uy, pz = z[p] + dt * uz;
    x[p] = px, y[p] = py, z[p] = pz;
    const double dx = px - x0[p], dy = py - y0[p], dz = pz - z0[p];
    max_d2 = std::max(max_d2, dx * dx + dy * dy + dz * dz);
  }
  check_out += check;
  return max_d2;
}

}  // namespace

double kick_then_kick_drift(std::size_t begin, std::size_t end, ParticleStore& store, const PebbleLoads& loads,
                            double kick_half_dt, double dt, const double* x0, const double* y0, const double* z0, double max_d2,
                            double& check) {
  return kick_then_kick_drift_range(begin, end, store, loads, kick_half_dt, dt, x0, y0, z0, max_d2, check);
}

double kick_drift(ParticleStore& s, double dt, const std::vector<double>& x0, const std::vector<double>& y0,
                  const std::vector<double>& z0, double max_d2) {
  const std::size_t n = s.size();
#pragma omp parallel reduction(max : max_d2)
  {
    // Contiguous shares, one per thread.
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
    max_d2 = std::max(max_d2, kick_drift_range(n * t / nt, n * (t + 1) / nt, s, dt, x0.data(), y0.data(), z0.data(), max_d2));
  }
  return max_d2;
}

void kick(ParticleStore& s, double dt) {
  const std::size_t n = s.size();
#pragma omp parallel
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
    kick_range(n * t / nt, n * (t + 1) / nt, s, dt);
  }
}

}  // namespace pebbledem::dem
