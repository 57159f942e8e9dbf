#include "dem/wall_forces.h"

#include <omp.h>

#include <cmath>
#include <cstdint>

#include "dem/contact_forces.h"
#include "dem/contact_results.h"
#include "dem/simd.h"
#include "physics/hertz_mindlin.h"

namespace pebbledem::dem {
using physics::ContactGeometry;
using physics::ContactLaw;
using physics::ContactPair;
using physics::TangentialHistory;

namespace {
// Columns of a wall's row in the terms table.
enum WallTerm : std::size_t { kNx, kNy, kNz, kOffset, kVelocity, kElastic, kShear, kFriction, kActive };
static_assert(kActive + 1 == kWallTermCount);

// One contact, the plain way (used with rolling resistance, whose torque has a branch).
void wall_contact(std::size_t k, const ParticleStore& s, const std::vector<PlaneWall>& walls, const ForceSettings& settings,
                  double dt, bool rolling, WallContacts& c) {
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

// The same arithmetic as wall_contact, operation by operation, over a range and branch-free: the
// wall list mixes touching and apart candidates about evenly, so the plain loop's branch was a
// coin toss per contact, and its scalar divisions and square roots ran one at a time.
PEBBLEDEM_SIMD_CLONES
void wall_kernel(std::size_t begin, std::size_t end, const ParticleStore& s, const double* __restrict terms, std::size_t walls,
                 double damping_factor, bool limit_force, double dt, WallContacts& c) {
  // One array per term, indexed by the wall (a gather the compiler can vectorise).
  const double* __restrict wall_nx = terms + kNx * walls;
  const double* __restrict wall_ny = terms + kNy * walls;
  const double* __restrict wall_nz = terms + kNz * walls;
  const double* __restrict wall_offset = terms + kOffset * walls;
  const double* __restrict wall_velocity = terms + kVelocity * walls;
  const double* __restrict wall_elastic = terms + kElastic * walls;
  const double* __restrict wall_shear = terms + kShear * walls;
  const double* __restrict wall_friction = terms + kFriction * walls;
  const double* __restrict wall_active = terms + kActive * walls;
  const std::uint32_t* __restrict pebble = c.pebble.data();
  const std::uint32_t* __restrict wall = c.wall.data();
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict z = s.z.data();
  const double* __restrict radius = s.radius.data();
  const double* __restrict vx = s.vx.data();
  const double* __restrict vy = s.vy.data();
  const double* __restrict vz = s.vz.data();
  const double* __restrict wx = s.wx.data();
  const double* __restrict wy = s.wy.data();
  const double* __restrict wz = s.wz.data();
  const double* __restrict elastic = s.elastic_compliance.data();
  const double* __restrict shear = s.shear_compliance.data();
  const double* __restrict mass = s.mass.data();
  const WallResults out = WallResults::of(c);
#pragma omp simd
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t i = pebble[k], w = wall[k];
    const double r = radius[i];
    const double gap = wall_nx[w] * x[i] + wall_ny[w] * y[i] + wall_nz[w] * z[i] - wall_offset[w];
    const bool touching = (wall_active[w] != 0.0) & (gap < r);  // & not &&: no branch in the loop
    ContactGeometry g;
    g.nx = wall_nx[w], g.ny = wall_ny[w], g.nz = wall_nz[w];
    g.overlap = touching ? r - gap : 0.0;
    const double arm = r - 0.5 * g.overlap;
    g.vx = vx[i] - wall_velocity[w] * g.nx + arm * (g.ny * wz[i] - g.nz * wy[i]);
    g.vy = vy[i] - wall_velocity[w] * g.ny + arm * (g.nz * wx[i] - g.nx * wz[i]);
    g.vz = vz[i] - wall_velocity[w] * g.nz + arm * (g.nx * wy[i] - g.ny * wx[i]);
    const ContactPair pair{1.0 / (elastic[i] + wall_elastic[w]), 1.0 / (shear[i] + wall_shear[w]), r, std::sqrt(mass[i])};
    const ContactLaw law{wall_friction[w], damping_factor, limit_force};
    TangentialHistory xi{out.sx[k], out.sy[k], out.sz[k]};
    const auto f = physics::evaluate_hertz_mindlin(g, pair, law, xi, dt);
    out.store(k, touching, g, xi, f);
  }
}

// Normal wall loads: a serial sum in contact order (few thousand terms), the same for any thread count.
void sum_wall_loads(const std::vector<PlaneWall>& walls, const WallContacts& c, std::vector<WallLoad>& loads) {
  loads.assign(walls.size(), WallLoad{});
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.normal_force[k] == 0.0 && c.force_x[k] == 0.0) continue;
    WallLoad& load = loads[c.wall[k]];
    const Vec3& n = walls[c.wall[k]].normal;
    const double along = c.force_x[k] * n.x + c.force_y[k] * n.y + c.force_z[k] * n.z;
    load.normal += along;  // the bed pushes the wall with minus the force the wall exerts
    ++load.contacts;
  }
}

}  // namespace

void fill_wall_terms(const std::vector<PlaneWall>& walls, std::vector<double>& terms) {
  const std::size_t n = walls.size();
  terms.resize(kWallTermCount * n);
  for (std::size_t w = 0; w < n; ++w) {
    const PlaneWall& wall = walls[w];
    terms[kNx * n + w] = wall.normal.x, terms[kNy * n + w] = wall.normal.y, terms[kNz * n + w] = wall.normal.z;
    terms[kOffset * n + w] = wall.offset, terms[kVelocity * n + w] = wall.velocity;
    terms[kElastic * n + w] = wall.elastic_compliance(), terms[kShear * n + w] = wall.shear_compliance();
    terms[kFriction * n + w] = wall.friction, terms[kActive * n + w] = wall.active ? 1.0 : 0.0;
  }
}

void compute_wall_contacts(std::size_t begin, std::size_t end, const ParticleStore& s, const std::vector<PlaneWall>& walls,
                           const std::vector<double>& wall_terms, const ForceSettings& settings, double dt, WallContacts& c) {
  if (settings.rolling_friction > 0.0 && !c.roll_x.empty()) {
    for (std::size_t k = begin; k < end; ++k) wall_contact(k, s, walls, settings, dt, true, c);
    return;
  }
  wall_kernel(begin, end, s, wall_terms.data(), walls.size(), settings.damping_factor, settings.limit_force, dt, c);
}

void compute_wall_forces(const ParticleStore& s, const std::vector<PlaneWall>& walls, const ForceSettings& settings,
                         double dt, WallContacts& c, std::vector<WallLoad>& loads) {
  std::vector<double> terms;
  fill_wall_terms(walls, terms);
  const std::size_t count = c.size();
#pragma omp parallel
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
    compute_wall_contacts(count * t / nt, count * (t + 1) / nt, s, walls, terms, settings, dt, c);
  }
  sum_wall_loads(walls, c, loads);
}

}  // namespace pebbledem::dem
