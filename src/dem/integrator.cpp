#include "dem/integrator.h"

#include <algorithm>
#include <cstddef>

namespace pebbledem::dem {

double kick_drift(ParticleStore& s, double dt, const std::vector<double>& x0, const std::vector<double>& y0,
                  const std::vector<double>& z0, double max_d2) {
  const double half = 0.5 * dt;
  const auto n = static_cast<std::ptrdiff_t>(s.size());
#pragma omp parallel for schedule(static) reduction(max : max_d2)
  for (std::ptrdiff_t pp = 0; pp < n; ++pp) {
    const auto p = static_cast<std::size_t>(pp);
    const double im = s.inv_mass[p], ii = s.inv_inertia[p];
    s.vx[p] += half * s.fx[p] * im, s.vy[p] += half * s.fy[p] * im, s.vz[p] += half * s.fz[p] * im;
    s.wx[p] += half * s.tx[p] * ii, s.wy[p] += half * s.ty[p] * ii, s.wz[p] += half * s.tz[p] * ii;
    s.x[p] += dt * s.vx[p], s.y[p] += dt * s.vy[p], s.z[p] += dt * s.vz[p];
    const double dx = s.x[p] - x0[p], dy = s.y[p] - y0[p], dz = s.z[p] - z0[p];
    max_d2 = std::max(max_d2, dx * dx + dy * dy + dz * dz);
  }
  return max_d2;
}

void kick(ParticleStore& s, double dt) {
  const double half = 0.5 * dt;
  const auto n = static_cast<std::ptrdiff_t>(s.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t pp = 0; pp < n; ++pp) {
    const auto p = static_cast<std::size_t>(pp);
    const double im = s.inv_mass[p], ii = s.inv_inertia[p];
    s.vx[p] += half * s.fx[p] * im, s.vy[p] += half * s.fy[p] * im, s.vz[p] += half * s.fz[p] * im;
    s.wx[p] += half * s.tx[p] * ii, s.wy[p] += half * s.ty[p] * ii, s.wz[p] += half * s.tz[p] * ii;
  }
}

}  // namespace pebbledem::dem
