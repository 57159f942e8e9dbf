#include "parallel/pebble_records.h"

#include <algorithm>
#include <numeric>

namespace pebbledem::parallel {

void pack_pebble(const dem::ParticleStore& s, std::size_t i, const std::vector<double>* x0, const std::vector<double>* y0,
                 const std::vector<double>* z0, std::vector<double>& out) {
  const double r[kPebbleRecord] = {
      static_cast<double>(s.id[i]), s.x[i], s.y[i], s.z[i], s.vx[i], s.vy[i], s.vz[i], s.wx[i], s.wy[i], s.wz[i],
      s.radius[i], s.elastic_compliance[i], s.shear_compliance[i], s.mass[i], s.fx[i], s.fy[i], s.fz[i], s.tx[i],
      s.ty[i], s.tz[i], s.density[i], s.youngs_modulus[i], s.poisson_ratio[i], s.crush_energy[i],
      x0 ? (*x0)[i] : 0.0, y0 ? (*y0)[i] : 0.0, z0 ? (*z0)[i] : 0.0};
  out.insert(out.end(), r, r + kPebbleRecord);
}

void unpack_pebble(const double* r, dem::ParticleStore& s, std::vector<double>* x0, std::vector<double>* y0,
                   std::vector<double>* z0) {
  const std::size_t i = s.add({r[1], r[2], r[3]}, r[10], r[20], r[21], r[22], r[23]);
  // Every value as sent (the derived ones too: no recomputation, so no chance of other bits).
  s.id[i] = static_cast<std::uint32_t>(r[0]);
  s.owner[i] = static_cast<std::uint32_t>(i);
  s.vx[i] = r[4], s.vy[i] = r[5], s.vz[i] = r[6];
  s.wx[i] = r[7], s.wy[i] = r[8], s.wz[i] = r[9];
  s.elastic_compliance[i] = r[11], s.shear_compliance[i] = r[12], s.mass[i] = r[13];
  s.fx[i] = r[14], s.fy[i] = r[15], s.fz[i] = r[16];
  s.tx[i] = r[17], s.ty[i] = r[18], s.tz[i] = r[19];
  if (x0) x0->push_back(r[24]), y0->push_back(r[25]), z0->push_back(r[26]);
}

void append_entries(const dem::HistorySnapshot& h, HistoryEntries& out) {
  for (std::size_t a = 0; a + 1 < h.pair_start.size(); ++a)
    for (std::uint32_t e = h.pair_start[a]; e < h.pair_start[a + 1]; ++e)
      out.pairs.insert(out.pairs.end(), {static_cast<double>(a), static_cast<double>(h.pair_other[e]), h.pair_sx[e], h.pair_sy[e], h.pair_sz[e]});
  for (std::size_t a = 0; a + 1 < h.wall_start.size(); ++a)
    for (std::uint32_t e = h.wall_start[a]; e < h.wall_start[a + 1]; ++e)
      out.walls.insert(out.walls.end(), {static_cast<double>(a), static_cast<double>(h.wall_index[e]), h.wall_sx[e], h.wall_sy[e], h.wall_sz[e]});
}

namespace {
// One CSR group of entries by key, in entry order.
void fill(const std::vector<double>& entries, std::size_t id_bound, std::vector<std::uint32_t>& start,
          std::vector<std::uint32_t>& other, std::vector<double>& sx, std::vector<double>& sy, std::vector<double>& sz) {
  const std::size_t count = entries.size() / kHistoryRecord;
  start.assign(id_bound + 1, 0);
  std::size_t kept = 0;
  for (std::size_t e = 0; e < count; ++e) {
    const auto key = static_cast<std::size_t>(entries[e * kHistoryRecord]);
    if (key < id_bound) ++start[key + 1], ++kept;
  }
  for (std::size_t i = 0; i < id_bound; ++i) start[i + 1] += start[i];
  other.resize(kept), sx.resize(kept), sy.resize(kept), sz.resize(kept);
  std::vector<std::uint32_t> at(start.begin(), start.end() - 1);
  for (std::size_t e = 0; e < count; ++e) {
    const double* r = &entries[e * kHistoryRecord];
    const auto key = static_cast<std::size_t>(r[0]);
    if (key >= id_bound) continue;
    const std::uint32_t slot = at[key]++;
    other[slot] = static_cast<std::uint32_t>(r[1]);
    sx[slot] = r[2], sy[slot] = r[3], sz[slot] = r[4];
  }
}
}  // namespace

dem::HistorySnapshot snapshot_from_entries(const HistoryEntries& entries, std::size_t id_bound) {
  dem::HistorySnapshot h;
  fill(entries.pairs, id_bound, h.pair_start, h.pair_other, h.pair_sx, h.pair_sy, h.pair_sz);
  fill(entries.walls, id_bound, h.wall_start, h.wall_index, h.wall_sx, h.wall_sy, h.wall_sz);
  return h;
}

}  // namespace pebbledem::parallel
