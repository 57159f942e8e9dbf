#include "dem/contact_list.h"

#include "common/vector_capacity.h"

namespace pebbledem::dem {

void PairContacts::resize(std::size_t n, bool rolling) {
  resize_with_headroom(first, n), resize_with_headroom(second, n);
  for (auto* v : {&shear_x, &shear_y, &shear_z, &force_x, &force_y, &force_z, &overlap, &arm_x, &arm_y, &arm_z})
    v->assign(n, 0.0);
  for (auto* v : {&roll_x, &roll_y, &roll_z}) v->assign(rolling ? n : 0, 0.0);
}

void WallContacts::resize(std::size_t n, bool rolling) {
  resize_with_headroom(pebble, n), resize_with_headroom(wall, n);
  for (auto* v : {&shear_x, &shear_y, &shear_z, &force_x, &force_y, &force_z, &normal_force, &overlap, &arm_x, &arm_y, &arm_z})
    v->assign(n, 0.0);
  for (auto* v : {&roll_x, &roll_y, &roll_z}) v->assign(rolling ? n : 0, 0.0);
}

}  // namespace pebbledem::dem
