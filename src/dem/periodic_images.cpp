#include "dem/periodic_images.h"

#include <omp.h>

#include <cmath>
#include <string>

#include "common/error.h"

namespace pebbledem::dem {

void wrap_into_box(ParticleStore& store, const Domain& domain) {
  std::vector<double>* coordinate[3] = {&store.x, &store.y, &store.z};
  for (int axis = 0; axis < 3; ++axis) {
    if (!domain.periodic[axis]) continue;
    const double lo = domain.lo[axis], length = domain.length(axis);
    auto& c = *coordinate[axis];
    for (std::size_t i = 0; i < store.size(); ++i) {
      if (c[i] < lo || c[i] >= lo + length) {
        c[i] -= std::floor((c[i] - lo) / length) * length;
        if (c[i] >= lo + length) c[i] -= length;  // rounding at the upper face
      }
    }
  }
}

void check_periodic_lengths(const Domain& domain, double cutoff) {
  for (int axis = 0; axis < 3; ++axis)
    if (domain.periodic[axis] && !(domain.length(axis) > 2.0 * cutoff))
      throw SimulationError("periodic length " + std::to_string(domain.length(axis)) + " m along axis " + std::to_string(axis) +
                            " is not above twice the neighbour cutoff " + std::to_string(cutoff) + " m");
}

std::vector<ImageOffset> build_periodic_ghosts(ParticleStore& store, const Domain& domain, double cutoff) {
  store.clear_ghosts();
  std::vector<ImageOffset> offsets;
  append_periodic_ghosts(store, domain, cutoff, offsets);
  return offsets;
}

void append_periodic_ghosts(ParticleStore& store, const Domain& domain, double cutoff, std::vector<ImageOffset>& offsets) {
  check_periodic_lengths(domain, cutoff);
  std::vector<double>* coordinate[3] = {&store.x, &store.y, &store.z};
  for (int axis = 0; axis < 3; ++axis) {
    if (!domain.periodic[axis]) continue;
    const double length = domain.length(axis);
    // Scan owned pebbles and the ghosts made for earlier axes, so edges and corners get images.
    const std::size_t scan_end = store.extended_size();
    for (std::size_t i = 0; i < scan_end; ++i) {
      const double c = (*coordinate[axis])[i];
      int direction = 0;
      if (c < domain.lo[axis] + cutoff) direction = +1;
      else if (c >= domain.hi[axis] - cutoff) direction = -1;
      if (direction == 0) continue;
      ImageOffset offset = i < store.size() ? ImageOffset{0, 0, 0} : offsets[i - store.size()];
      offset[axis] = static_cast<std::int8_t>(offset[axis] + direction);
      Vec3 shift{0, 0, 0};
      (axis == 0 ? shift.x : axis == 1 ? shift.y : shift.z) = direction * length;
      store.add_ghost(i, shift);
      offsets.push_back(offset);
    }
  }
}

namespace {
// Ghost k (entry n + k) from its owner.
inline void refresh_ghost(ParticleStore& store, const std::vector<ImageOffset>& offsets, std::size_t n, double lx, double ly,
                          double lz, std::size_t k) {
  const std::size_t g = n + k;
  const std::size_t o = store.owner[g];
  if (o == g) return;  // a halo copy: refreshed by the halo exchange
  const auto& off = offsets[k];
  store.x[g] = store.x[o] + off[0] * lx;
  store.y[g] = store.y[o] + off[1] * ly;
  store.z[g] = store.z[o] + off[2] * lz;
  store.vx[g] = store.vx[o], store.vy[g] = store.vy[o], store.vz[g] = store.vz[o];
  store.wx[g] = store.wx[o], store.wy[g] = store.wy[o], store.wz[g] = store.wz[o];
}
}  // namespace

void refresh_ghost_range(ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>& offsets, std::size_t begin,
                         std::size_t end) {
  const std::size_t n = store.size();
  const double lx = domain.length(0), ly = domain.length(1), lz = domain.length(2);
  for (std::size_t k = begin; k < end; ++k) refresh_ghost(store, offsets, n, lx, ly, lz, k);
}

void refresh_ghost_list(ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>& offsets,
                        const std::uint32_t* entries, std::size_t count) {
  const std::size_t n = store.size();
  const double lx = domain.length(0), ly = domain.length(1), lz = domain.length(2);
  for (std::size_t e = 0; e < count; ++e) refresh_ghost(store, offsets, n, lx, ly, lz, entries[e] - n);
}

void refresh_ghosts_shared(ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>& offsets) {
  const auto t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
  const std::size_t count = offsets.size();
  refresh_ghost_range(store, domain, offsets, count * t / nt, count * (t + 1) / nt);
#pragma omp barrier
}

void refresh_ghosts(ParticleStore& store, const Domain& domain, const std::vector<ImageOffset>& offsets) {
#pragma omp parallel
  refresh_ghosts_shared(store, domain, offsets);
}

}  // namespace pebbledem::dem
