#pragma once
// Where a contact kernel (pebble-pebble or pebble-wall) writes contact k's evaluation: its spring,
// normal force, overlap, total force and n x F_t, each masked to an exact zero when the candidate
// is apart (LIGGGHTS resets the history when a contact opens). One definition for both kernels,
// so that they keep the same layout and the same masking. Branch-free: inlined in `omp simd` loops.
#include <cstddef>

#include "dem/simd.h"
#include "physics/hertz_mindlin.h"

namespace pebbledem::dem {

struct ContactResults {
  double* __restrict sx;
  double* __restrict sy;
  double* __restrict sz;
  double* __restrict fx;
  double* __restrict fy;
  double* __restrict fz;
  double* __restrict fn;
  double* __restrict ov;
  double* __restrict ax;
  double* __restrict ay;
  double* __restrict az;

  // PairContacts and WallContacts alike (the same per-contact arrays).
  template <class Contacts>
  static ContactResults of(Contacts& c) {
    return {c.shear_x.data(),      c.shear_y.data(), c.shear_z.data(), c.force_x.data(), c.force_y.data(), c.force_z.data(),
            c.normal_force.data(), c.overlap.data(), c.arm_x.data(),   c.arm_y.data(),   c.arm_z.data()};
  }

  PEBBLEDEM_ALWAYS_INLINE void store(std::size_t k, bool touching, const physics::ContactGeometry& g,
                                     const physics::TangentialHistory& xi, const physics::ContactForce& f) const {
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
};

}  // namespace pebbledem::dem
