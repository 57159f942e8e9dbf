#pragma once
// Where a contact kernel (pebble-pebble or pebble-wall) writes contact k's evaluation: its spring,
// overlap, total force and n x F_t, and for a wall contact its normal force, each masked to an
// exact zero when the candidate is apart (LIGGGHTS resets the history when a contact opens). One
// definition for both kernels, so that they keep the same layout and the same masking.
// Branch-free: inlined in `omp simd` loops.
//
// A pair's normal force is not stored: nothing in a step reads it, and the outputs take it as
// F . n from the settled positions (dem/pair_normal_force.h), 8 B a pair less to hold and to write
// at every step. The wall contacts, a few in a hundred of the candidates, keep theirs for the wall
// loads' sums.
#include <cstddef>

#include "dem/simd.h"
#include "physics/hertz_mindlin.h"

namespace pebbledem::dem {

template <bool kStoresNormalForce>
struct ContactResultsOf {
  double* __restrict sx;
  double* __restrict sy;
  double* __restrict sz;
  double* __restrict fx;
  double* __restrict fy;
  double* __restrict fz;
  double* __restrict fn;  // null for pairs
  double* __restrict ov;
  double* __restrict ax;
  double* __restrict ay;
  double* __restrict az;

  template <class Contacts>
  static ContactResultsOf of(Contacts& c) {
    double* normal = nullptr;
    if constexpr (kStoresNormalForce) normal = c.normal_force.data();
    return {c.shear_x.data(), c.shear_y.data(), c.shear_z.data(), c.force_x.data(), c.force_y.data(), c.force_z.data(),
            normal,           c.overlap.data(), c.arm_x.data(),   c.arm_y.data(),   c.arm_z.data()};
  }

  PEBBLEDEM_ALWAYS_INLINE void store(std::size_t k, bool touching, const physics::ContactGeometry& g,
                                     const physics::TangentialHistory& xi, const physics::ContactForce& f) const {
    sx[k] = touching ? xi.x : 0.0;
    sy[k] = touching ? xi.y : 0.0;
    sz[k] = touching ? xi.z : 0.0;
    if constexpr (kStoresNormalForce) fn[k] = touching ? f.normal : 0.0;
    ov[k] = g.overlap;
    fx[k] = touching ? f.normal * g.nx + f.tx : 0.0;
    fy[k] = touching ? f.normal * g.ny + f.ty : 0.0;
    fz[k] = touching ? f.normal * g.nz + f.tz : 0.0;
    ax[k] = touching ? g.ny * f.tz - g.nz * f.ty : 0.0;
    ay[k] = touching ? g.nz * f.tx - g.nx * f.tz : 0.0;
    az[k] = touching ? g.nx * f.ty - g.ny * f.tx : 0.0;
  }
};
using PairResults = ContactResultsOf<false>;
using WallResults = ContactResultsOf<true>;

}  // namespace pebbledem::dem
