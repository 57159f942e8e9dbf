#include "dem/contact_forces.h"

#include <cmath>
#include <cstddef>

namespace pebbledem::dem {
using physics::ContactGeometry;
using physics::ContactLaw;
using physics::ContactPair;
using physics::TangentialHistory;

void compute_pair_forces(const ParticleStore& s, const ForceSettings& settings, double dt, PairContacts& c) {
  const ContactLaw law{settings.friction, settings.damping_factor, settings.limit_force};
  const bool rolling = settings.rolling_friction > 0.0 && !c.roll_x.empty();
  const auto count = static_cast<std::ptrdiff_t>(c.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t kk = 0; kk < count; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const std::size_t i = c.first[k], j = c.second[k];
    const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double reach = s.radius[i] + s.radius[j];
    if (r2 >= reach * reach) {
      // Apart: the spring is released (LIGGGHTS resets history when a contact opens).
      c.shear_x[k] = c.shear_y[k] = c.shear_z[k] = 0.0;
      c.force_x[k] = c.force_y[k] = c.force_z[k] = c.normal_force[k] = c.overlap[k] = 0.0;
      c.arm_x[k] = c.arm_y[k] = c.arm_z[k] = 0.0;
      if (rolling) c.roll_x[k] = c.roll_y[k] = c.roll_z[k] = 0.0;
      continue;
    }
    const double distance = std::sqrt(r2);
    const double inv_distance = 1.0 / distance;
    ContactGeometry g;
    g.nx = dx * inv_distance, g.ny = dy * inv_distance, g.nz = dz * inv_distance;
    g.overlap = reach - distance;
    // Contact-point relative velocity: v_i - v_j + n x (c_i w_i + c_j w_j), with the lever arms
    // c = r - delta/2 to the middle of the overlap (LIGGGHTS' cri, crj). Both pebbles' contact
    // points then coincide, so the tangential force pair exerts no net moment and angular
    // momentum is conserved; arms of the full radii r lose O(delta/r) of it in every impact.
    const double c_i = s.radius[i] - 0.5 * g.overlap, c_j = s.radius[j] - 0.5 * g.overlap;
    const double ax = c_i * s.wx[i] + c_j * s.wx[j];
    const double ay = c_i * s.wy[i] + c_j * s.wy[j];
    const double az = c_i * s.wz[i] + c_j * s.wz[j];
    g.vx = s.vx[i] - s.vx[j] + (g.ny * az - g.nz * ay);
    g.vy = s.vy[i] - s.vy[j] + (g.nz * ax - g.nx * az);
    g.vz = s.vz[i] - s.vz[j] + (g.nx * ay - g.ny * ax);
    const ContactPair pair{1.0 / (s.elastic_compliance[i] + s.elastic_compliance[j]),
                           1.0 / (s.shear_compliance[i] + s.shear_compliance[j]),
                           s.radius[i] * s.radius[j] / reach, s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j])};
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
      const auto m = physics::rolling_resistance_torque(settings.rolling_friction, pair.R_star, f.normal,
                                                        s.wx[i] - s.wx[j], s.wy[i] - s.wy[j], s.wz[i] - s.wz[j]);
      c.roll_x[k] = m.x, c.roll_y[k] = m.y, c.roll_z[k] = m.z;
    }
  }
}

void compute_wall_forces(const ParticleStore& s, const std::vector<PlaneWall>& walls, const ForceSettings& settings,
                         double dt, WallContacts& c, std::vector<WallLoad>& loads) {
  const bool rolling = settings.rolling_friction > 0.0 && !c.roll_x.empty();
  const auto count = static_cast<std::ptrdiff_t>(c.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t kk = 0; kk < count; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const std::size_t i = c.pebble[k];
    const PlaneWall& w = walls[c.wall[k]];
    const double gap = w.distance(s.x[i], s.y[i], s.z[i]);
    if (!w.active || gap >= s.radius[i]) {
      c.shear_x[k] = c.shear_y[k] = c.shear_z[k] = 0.0;
      c.force_x[k] = c.force_y[k] = c.force_z[k] = c.normal_force[k] = c.overlap[k] = 0.0;
      c.arm_x[k] = c.arm_y[k] = c.arm_z[k] = 0.0;
      if (rolling) c.roll_x[k] = c.roll_y[k] = c.roll_z[k] = 0.0;
      continue;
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
                           1.0 / (s.shear_compliance[i] + w.shear_compliance()), r, s.mass[i]};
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

void gather_forces(ParticleStore& s, const PairContacts& pairs, const WallContacts& walls, const ForceSettings& settings) {
  const bool pair_rolling = !pairs.roll_x.empty();
  const bool wall_rolling = !walls.roll_x.empty();
  const auto n = static_cast<std::ptrdiff_t>(s.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t pp = 0; pp < n; ++pp) {
    const auto p = static_cast<std::size_t>(pp);
    const double r = s.radius[p];
    double fx = 0, fy = 0, fz = s.mass[p] * settings.gravity_z;
    double tx = 0, ty = 0, tz = 0;
    for (std::uint32_t e = pairs.gather_start[p]; e < pairs.gather_start[p + 1]; ++e) {
      const std::uint32_t entry = pairs.gather_index[e];
      const std::size_t k = entry >> 1;
      const double sign = (entry & 1u) ? -1.0 : 1.0;  // the second pebble feels the opposite force
      fx += sign * pairs.force_x[k], fy += sign * pairs.force_y[k], fz += sign * pairs.force_z[k];
      // Torque -(r - delta/2) (n x F_t) on both pebbles: n and F_t both flip for the second one.
      const double arm = r - 0.5 * pairs.overlap[k];
      tx -= arm * pairs.arm_x[k], ty -= arm * pairs.arm_y[k], tz -= arm * pairs.arm_z[k];
      if (pair_rolling) tx += sign * pairs.roll_x[k], ty += sign * pairs.roll_y[k], tz += sign * pairs.roll_z[k];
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
  }
}

}  // namespace pebbledem::dem
