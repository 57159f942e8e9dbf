#include "dem/neighbor_search.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/error.h"
#include "dem/gather_table.h"
#include "dem/pair_orientation.h"

namespace pebbledem::dem {
namespace {

// Builds CSR offsets `start` (size n+1) from per-entry keys.
void csr_offsets(const std::vector<std::uint32_t>& keys, std::size_t n, std::vector<std::uint32_t>& start) {
  start.assign(n + 1, 0);
  for (auto k : keys) ++start[k + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
}

}  // namespace

namespace {

// The entries of a contact list whose spring is not zero, grouped by key(k) < n_ids through the
// CSR offsets `start`, in list order within a group, with other(k) and the spring of each, into
// the capacity these arrays already hold and without scratch: `start` counts the groups, serves
// as each group's cursor while filling, then is shifted back one group.
template <class Contacts, class Key, class Other>
void group_springs(const Contacts& c, std::size_t n_ids, Key key, Other other, std::vector<std::uint32_t>& start,
                   std::vector<std::uint32_t>& others, std::vector<double>& sx, std::vector<double>& sy, std::vector<double>& sz) {
  const auto touching = [&c](std::size_t k) { return c.shear_x[k] != 0.0 || c.shear_y[k] != 0.0 || c.shear_z[k] != 0.0; };
  start.assign(n_ids + 1, 0);
  for (std::size_t k = 0; k < c.size(); ++k)
    if (touching(k)) ++start[key(k) + 1];
  for (std::size_t i = 0; i < n_ids; ++i) start[i + 1] += start[i];
  const std::size_t total = start[n_ids];
  others.resize(total), sx.resize(total), sy.resize(total), sz.resize(total);
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!touching(k)) continue;
    const std::uint32_t slot = start[key(k)]++;
    others[slot] = other(k);
    sx[slot] = c.shear_x[k], sy[slot] = c.shear_y[k], sz[slot] = c.shear_z[k];
  }
  for (std::size_t i = n_ids; i > 0; --i) start[i] = start[i - 1];  // each group's end back to its start
  start[0] = 0;
}

}  // namespace

void take_history_snapshot(const ParticleStore& store, const PairContacts& pairs, const WallContacts& wall_contacts,
                           HistorySnapshot& h) {
  // Ids are stable but need not be dense (crushed pebbles may have been removed); halo copies of
  // other ranks' pebbles carry ids too.
  std::size_t n_ids = 0;
  for (auto id : store.id) n_ids = std::max<std::size_t>(n_ids, std::size_t{id} + 1);
  for (auto id : store.ghost_id) n_ids = std::max<std::size_t>(n_ids, std::size_t{id} + 1);
  // Pairs that touch (non-zero spring) are the only history worth keeping.
  group_springs(
      pairs, n_ids, [&](std::size_t k) { return store.pebble_id(pairs.first[k]); },
      [&](std::size_t k) { return store.pebble_id(pairs.second[k]); }, h.pair_start, h.pair_other, h.pair_sx, h.pair_sy,
      h.pair_sz);
  group_springs(
      wall_contacts, n_ids, [&](std::size_t k) { return store.id[wall_contacts.pebble[k]]; },
      [&](std::size_t k) { return wall_contacts.wall[k]; }, h.wall_start, h.wall_index, h.wall_sx, h.wall_sy, h.wall_sz);
}

HistorySnapshot take_history_snapshot(const ParticleStore& store, const PairContacts& pairs,
                                      const WallContacts& wall_contacts) {
  HistorySnapshot h;
  take_history_snapshot(store, pairs, wall_contacts, h);
  return h;
}

namespace {

// Along a periodic axis, a rank of a run split along that axis holds two clusters of entries: its
// sub-domain with its halo, and across the wrap the raw halo copies from the far face with the
// images of its own pebbles there (docs/scaling.md); between them lies most of the period, empty.
// A grid over both would span the whole period, mostly empty cells (or cells grown to bound its
// memory). The entries above the widest empty gap are binned one period lower instead: no pair
// spans an empty stretch as wide as a cell, so the clusters share cells without any pair between
// them being missed, and a uniform shift keeps every cluster's neighbours in adjacent cells. The
// distances are still taken from the raw positions. Returns the coordinate from which entries are
// binned one period lower (+inf: no fold; a serial run's bed fills the period, never folded).
double fold_above_widest_gap(const std::vector<double>& c, std::size_t n, double lo, double hi, double cell_size, double period) {
  const double span = hi - lo;
  if (!(span > 4.0 * cell_size) || !(period > 0)) return INFINITY;
  const double bins_wanted = std::min(std::floor(span / cell_size) + 1.0, 2.0 * static_cast<double>(n) + 64.0);
  const auto bins = static_cast<std::size_t>(bins_wanted);
  const double width = span / static_cast<double>(bins - 1);  // bins of at least a cell
  std::vector<std::uint8_t> occupied(bins, 0);
  for (std::size_t i = 0; i < n; ++i) occupied[static_cast<std::size_t>((c[i] - lo) / width)] = 1;
  std::size_t best_begin = 0, best_length = 0;
  for (std::size_t b = 0; b < bins;) {
    if (occupied[b]) {
      ++b;
      continue;
    }
    std::size_t e = b;
    while (e < bins && !occupied[e]) ++e;
    if (e - b > best_length) best_begin = b, best_length = e - b;
    b = e;
  }
  // A gap of at least 4 bins (bin() keeps the fold only if it shortens the grid by a quarter).
  if (best_length < 4) return INFINITY;
  // Fold in the middle of the gap: two empty bins or more from any entry, whatever the rounding.
  return lo + (static_cast<double>(best_begin) + 0.5 * static_cast<double>(best_length)) * width;
}

}  // namespace

void NeighborSearch::bin(const ParticleStore& s, const Domain& domain, double cell_size) {
  const std::size_t n = s.extended_size();
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t i = 0; i < n; ++i) {
    lo[0] = std::min(lo[0], s.x[i]), hi[0] = std::max(hi[0], s.x[i]);
    lo[1] = std::min(lo[1], s.y[i]), hi[1] = std::max(hi[1], s.y[i]);
    lo[2] = std::min(lo[2], s.z[i]), hi[2] = std::max(hi[2], s.z[i]);
  }
  if (n == 0) lo[0] = lo[1] = lo[2] = hi[0] = hi[1] = hi[2] = 0.0;  // no pebble here (a rank before its share arrives)
  // A run that has blown up: min/max skip NaN (which would then index outside the grid) and an
  // infinite extent never fits the cell bound below (the loop would not end).
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.z[i]))
      throw SimulationError("pebble " + std::to_string(s.pebble_id(i)) +
                            " has a non-finite position at a neighbour-list rebuild: the run has blown up "
                            "(time step too large for the stiffest contact?)");
  const std::vector<double>* coordinate[3] = {&s.x, &s.y, &s.z};
  for (int a = 0; a < 3; ++a) {
    fold_at_[a] = INFINITY;
    period_[a] = domain.periodic[a] ? domain.length(a) : 0.0;
    if (!domain.periodic[a]) continue;
    fold_at_[a] = fold_above_widest_gap(*coordinate[a], n, lo[a], hi[a], cell_size, period_[a]);
    if (!std::isfinite(fold_at_[a])) continue;
    double folded_lo = INFINITY, folded_hi = -INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
      const double c = folded(a, (*coordinate[a])[i]);
      folded_lo = std::min(folded_lo, c), folded_hi = std::max(folded_hi, c);
    }
    if (folded_hi - folded_lo > 0.75 * (hi[a] - lo[a])) fold_at_[a] = INFINITY;  // hardly shorter: keep the raw grid
    else lo[a] = folded_lo, hi[a] = folded_hi;
  }
  // Bound the grid's memory whatever the spread of the pebbles (a pebble flying off must not
  // allocate a huge grid): at most ~2 cells per pebble, cells grown if needed.
  const double max_cells = 2.0 * static_cast<double>(n) + 64.0;
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) total *= std::floor((hi[a] - lo[a]) / cell_size) + 1.0;
    if (total <= max_cells) break;
    cell_size *= 1.25;
  }
  inverse_cell_ = 1.0 / cell_size;
  for (int a = 0; a < 3; ++a) {
    origin_[a] = lo[a];
    cells_[a] = static_cast<int>(std::floor((hi[a] - lo[a]) * inverse_cell_)) + 1;
  }
  const std::size_t total = static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2];
  cell_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = static_cast<std::size_t>((folded(0, s.x[i]) - origin_[0]) * inverse_cell_);
    const auto cy = static_cast<std::size_t>((folded(1, s.y[i]) - origin_[1]) * inverse_cell_);
    const auto cz = static_cast<std::size_t>((folded(2, s.z[i]) - origin_[2]) * inverse_cell_);
    cell_of_[i] = static_cast<std::uint32_t>((cz * cells_[1] + cy) * cells_[0] + cx);
  }
  csr_offsets(cell_of_, total, cell_start_);
  cell_items_.resize(n);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_items_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
}

void NeighborSearch::build_pairs(const ParticleStore& s, double skin, PairContacts& pairs) {
  const std::size_t n = s.size();
  const int threads = omp_get_max_threads();
  thread_first_.resize(static_cast<std::size_t>(threads));
  thread_second_.resize(static_cast<std::size_t>(threads));
  int used_threads = 1;
#pragma omp parallel num_threads(threads)
  {
    // Contiguous blocks of pebbles per thread, concatenated in thread order: the list is ordered
    // by first pebble, then by a fixed cell scan, whatever the thread count.
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
#pragma omp single
    used_threads = nt;
    const std::size_t begin = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt);
    const std::size_t end = n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(nt);
    auto& out_first = thread_first_[static_cast<std::size_t>(t)];
    auto& out_second = thread_second_[static_cast<std::size_t>(t)];
    out_first.clear(), out_second.clear();
    // About the last list's share and a little more, so that the lists rarely grow by doubling
    // (whose spare capacity the pair list would keep).
    const std::size_t expected = last_total_ / static_cast<std::size_t>(nt) + last_total_ / (16 * static_cast<std::size_t>(nt)) + 64;
    out_first.reserve(expected), out_second.reserve(expected);
    // A pebble's candidates are its cell's and its 26 neighbours'; along x, three neighbouring
    // cells are consecutive in the grid and so in cell_items_: one range per (dz, dy), 9 in all,
    // scanned in the order of the cells and of their items. Each candidate is written to `kept`
    // and kept or not by advancing the count (no branch on the test: about one candidate in ten
    // is kept, at random, which a branch would mispredict).
    std::vector<std::uint32_t> kept;
    for (std::size_t p = begin; p < end; ++p) {
      const std::uint32_t c = cell_of_[p];
      const int cx = static_cast<int>(c % static_cast<std::uint32_t>(cells_[0]));
      const int cy = static_cast<int>((c / static_cast<std::uint32_t>(cells_[0])) % static_cast<std::uint32_t>(cells_[1]));
      const int cz = static_cast<int>(c / static_cast<std::uint32_t>(cells_[0] * cells_[1]));
      const int x_lo = std::max(cx - 1, 0), x_hi = std::min(cx + 1, cells_[0] - 1);
      const std::uint32_t id_p = s.id[p];
      const double xp = s.x[p], yp = s.y[p], zp = s.z[p], rp = s.radius[p];
      const double* along = listed_along_;
      const double cp = along[p];
      std::size_t count = 0;
      for (int dz = -1; dz <= 1; ++dz) {
        const int z = cz + dz;
        if (z < 0 || z >= cells_[2]) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int y = cy + dy;
          if (y < 0 || y >= cells_[1]) continue;
          const std::size_t row = (static_cast<std::size_t>(z) * cells_[1] + y) * cells_[0];
          const std::uint32_t e0 = cell_start_[row + x_lo], e1 = cell_start_[row + x_hi + 1];
          if (kept.size() < count + (e1 - e0)) kept.resize(2 * (count + (e1 - e0)));
          std::uint32_t* out = kept.data();
          for (std::uint32_t e = e0; e < e1; ++e) {
            const std::uint32_t q = cell_items_[e];
            // Each physical pair once, from its lower pebble along the orientation axis, raw
            // (`first`), to the other or the image of it near (`second`): the frame of a pair
            // across a periodic face and the side of every pair are then fixed by positions and
            // ids, not by memory order or by the split between ranks (pairs whose first is a halo
            // copy: append_halo_first_pairs).
            const std::uint32_t id_q = q < n ? s.id[q] : s.ghost_id[q - n];
            const double ddx = xp - s.x[q], ddy = yp - s.y[q], ddz = zp - s.z[q];
            const double reach = rp + s.radius[q] + skin;
            const bool keep =
                listed_from(id_p, cp, id_q, along[q], image_along(q, n)) & (ddx * ddx + ddy * ddy + ddz * ddz < reach * reach);
            out[count] = q;
            count += keep;
          }
        }
      }
      out_second.insert(out_second.end(), kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(count));
      out_first.insert(out_first.end(), count, static_cast<std::uint32_t>(p));
    }
  }
  // Concatenate in thread order into thread 0's lists and hand those to the pair list (a swap, no
  // second copy of the indices), then free the scratch: memory peaks at rebuilds.
  auto& first0 = thread_first_[0];
  auto& second0 = thread_second_[0];
  for (int t = 1; t < used_threads; ++t) {
    auto& f = thread_first_[static_cast<std::size_t>(t)];
    auto& g = thread_second_[static_cast<std::size_t>(t)];
    first0.insert(first0.end(), f.begin(), f.end());
    second0.insert(second0.end(), g.begin(), g.end());
    std::vector<std::uint32_t>().swap(f), std::vector<std::uint32_t>().swap(g);
  }
  const std::size_t total = first0.size();
  last_total_ = total;
  if (first0.capacity() > total + total / 8 + 64) first0.shrink_to_fit(), second0.shrink_to_fit();
  pairs.first.swap(first0), pairs.second.swap(second0);
  std::vector<std::uint32_t>().swap(first0), std::vector<std::uint32_t>().swap(second0);
  pairs.resize(total, rolling_);
  append_halo_first_pairs(s, skin, pairs);
  // Each pebble's run sorted by partner id, and its gather list (the pairs it is second of) too:
  // the order of its sum is then fixed by ids alone (dem/gather_table.h).
  build_gather_table(s, pairs);
}

// Pairs listed from a halo copy h of another rank's pebble (dem/pair_orientation.h) whose other
// pebble is local (owned, or an image of an owned one): `first` is h, so that they are in the frame
// and the orientation the serial run and h's own rank use. The owned pebbles' scan above leaves
// them out.
// Appended after the owned pebbles' runs (the list stays sorted by first). None in a serial run.
void NeighborSearch::append_halo_first_pairs(const ParticleStore& s, double skin, PairContacts& pairs) {
  const std::size_t n = s.size(), m = s.extended_size();
  std::vector<std::uint32_t> first, second;
  const double* along = listed_along_;
  for (std::size_t h = n; h < m; ++h) {
    if (s.owner[h] != h) continue;
    const std::uint32_t c = cell_of_[h];
    const int cx = static_cast<int>(c % static_cast<std::uint32_t>(cells_[0]));
    const int cy = static_cast<int>((c / static_cast<std::uint32_t>(cells_[0])) % static_cast<std::uint32_t>(cells_[1]));
    const int cz = static_cast<int>(c / static_cast<std::uint32_t>(cells_[0] * cells_[1]));
    for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, cells_[2] - 1); ++z)
      for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, cells_[1] - 1); ++y)
        for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, cells_[0] - 1); ++x) {
          const std::size_t cell = (static_cast<std::size_t>(z) * cells_[1] + y) * cells_[0] + x;
          for (std::uint32_t e = cell_start_[cell]; e < cell_start_[cell + 1]; ++e) {
            const std::uint32_t q = cell_items_[e];
            if (s.owner[q] >= n) continue;
            if (!listed_from(s.ghost_id[h - n], along[h], s.pebble_id(q), along[q], image_along(q, n))) continue;
            const double ddx = s.x[h] - s.x[q], ddy = s.y[h] - s.y[q], ddz = s.z[h] - s.z[q];
            const double reach = s.radius[h] + s.radius[q] + skin;
            if (ddx * ddx + ddy * ddy + ddz * ddz < reach * reach) first.push_back(static_cast<std::uint32_t>(h)), second.push_back(q);
          }
        }
  }
  if (first.empty()) return;
  const std::size_t total = pairs.size() + first.size();
  pairs.first.insert(pairs.first.end(), first.begin(), first.end());
  pairs.second.insert(pairs.second.end(), second.begin(), second.end());
  pairs.resize(total, rolling_);
}

void NeighborSearch::build_wall_contacts(const ParticleStore& s, const std::vector<PlaneWall>& walls, double skin,
                                         WallContacts& wc) {
  const std::size_t n = s.size();
  std::vector<std::uint32_t> pebble, wall;
  for (std::size_t p = 0; p < n; ++p)
    for (std::size_t w = 0; w < walls.size(); ++w)
      if (walls[w].active && walls[w].distance(s.x[p], s.y[p], s.z[p]) < s.radius[p] + skin) {
        pebble.push_back(static_cast<std::uint32_t>(p));
        wall.push_back(static_cast<std::uint32_t>(w));
      }
  wc.resize(pebble.size(), rolling_);
  wc.pebble = std::move(pebble);
  wc.wall = std::move(wall);
  csr_offsets(wc.pebble, n, wc.gather_start);
  wc.gather_index.resize(wc.size());
  for (std::uint32_t k = 0; k < wc.size(); ++k) wc.gather_index[k] = k;  // already grouped by pebble
}

void NeighborSearch::build(const ParticleStore& s, const Domain& domain, const std::vector<ImageOffset>& image_offsets,
                           const std::vector<double>& listed_along, const std::vector<PlaneWall>& walls, double skin, bool rolling,
                           const HistorySnapshot& history, PairContacts& pairs, WallContacts& wall_contacts) {
  double max_radius = 0.0;  // over ghosts too: a halo copy may be larger than any owned pebble
  for (std::size_t i = 0; i < s.extended_size(); ++i) max_radius = std::max(max_radius, s.radius[i]);
  rolling_ = rolling;
  const std::size_t n = s.size(), m = s.extended_size();
  if (image_offsets.size() != m - n || listed_along.size() != m)
    throw std::logic_error("NeighborSearch::build: an image offset per ghost and a listed coordinate per entry expected");
  const auto axis = static_cast<std::size_t>(orientation_axis(domain));
  listed_along_ = listed_along.data();
  static_assert(sizeof(ImageOffset) == 3, "image offsets are read as three bytes a ghost");
  image_offset_along_ = image_offsets.empty() ? nullptr : image_offsets.front().data() + axis;
  bin(s, domain, 2.0 * max_radius + skin);
  build_pairs(s, skin, pairs);
  build_wall_contacts(s, walls, skin, wall_contacts);
  // The grid is needed only here: give its ~16 B a pebble back until the next build.
  for (auto* v : {&cell_start_, &cell_items_, &cell_of_}) std::vector<std::uint32_t>().swap(*v);
  listed_along_ = nullptr, image_offset_along_ = nullptr;

  // Restore history: look the pair up under its first pebble's id, or flipped under the other's.
  if (!history.pair_start.empty()) {
    const std::size_t n_ids = history.pair_start.size() - 1;
    const auto count = static_cast<std::ptrdiff_t>(pairs.size());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t kk = 0; kk < count; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      const std::uint32_t a = s.pebble_id(pairs.first[k]), b = s.pebble_id(pairs.second[k]);
      if (a >= n_ids || b >= n_ids) continue;
      for (std::uint32_t e = history.pair_start[a]; e < history.pair_start[a + 1]; ++e)
        if (history.pair_other[e] == b) {
          pairs.shear_x[k] = history.pair_sx[e], pairs.shear_y[k] = history.pair_sy[e], pairs.shear_z[k] = history.pair_sz[e];
          goto next_pair;
        }
      for (std::uint32_t e = history.pair_start[b]; e < history.pair_start[b + 1]; ++e)
        if (history.pair_other[e] == a) {
          pairs.shear_x[k] = -history.pair_sx[e], pairs.shear_y[k] = -history.pair_sy[e], pairs.shear_z[k] = -history.pair_sz[e];
          break;
        }
    next_pair:;
    }
  }
  if (!history.wall_start.empty()) {
    const std::size_t n_ids = history.wall_start.size() - 1;
    for (std::size_t k = 0; k < wall_contacts.size(); ++k) {
      const std::uint32_t a = s.id[wall_contacts.pebble[k]];
      if (a >= n_ids) continue;
      for (std::uint32_t e = history.wall_start[a]; e < history.wall_start[a + 1]; ++e)
        if (history.wall_index[e] == wall_contacts.wall[k]) {
          wall_contacts.shear_x[k] = history.wall_sx[e], wall_contacts.shear_y[k] = history.wall_sy[e];
          wall_contacts.shear_z[k] = history.wall_sz[e];
          break;
        }
    }
  }
}

std::vector<double> listed_along_now(const ParticleStore& s, const Domain& domain) {
  const int axis = orientation_axis(domain);
  const std::vector<double>& c = axis == 0 ? s.x : axis == 1 ? s.y : s.z;
  std::vector<double> along(s.extended_size());
  for (std::size_t e = 0; e < along.size(); ++e) along[e] = c[s.owner[e] < e ? s.owner[e] : e];
  return along;
}

std::size_t NeighborSearch::memory_bytes() const {
  std::size_t b = (cell_start_.capacity() + cell_items_.capacity() + cell_of_.capacity()) * sizeof(std::uint32_t);
  for (const auto& v : thread_first_) b += v.capacity() * sizeof(std::uint32_t);
  for (const auto& v : thread_second_) b += v.capacity() * sizeof(std::uint32_t);
  return b;
}

}  // namespace pebbledem::dem
