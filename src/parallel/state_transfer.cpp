#include "parallel/state_transfer.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "dem/neighbor_search.h"
#include "parallel/communicator.h"
#include "parallel/pebble_records.h"

namespace pebbledem::parallel {
namespace {

// Concatenates every rank's `local` on rank 0 (rank order); other ranks get an empty vector.
template <class T>
std::vector<T> gather_on_root(const std::vector<T>& local) {
  Communicator& comm = world();
  if (comm.size() < 2) return local;
  const std::vector<char> bytes =
      comm.gather(std::span<const char>(reinterpret_cast<const char*>(local.data()), local.size() * sizeof(T)), 0);
  std::vector<T> out(bytes.size() / sizeof(T));
  if (!bytes.empty()) std::memcpy(static_cast<void*>(out.data()), bytes.data(), bytes.size());
  return out;
}

int my_rank() { return world().rank(); }

}  // namespace

dem::SimulationState block_of_state(dem::SimulationState whole, int rank, int ranks) {
  if (!dem::is_list_free(whole)) throw std::logic_error("block_of_state: the state has lists");
  const std::size_t n = whole.particles.size(), r = static_cast<std::size_t>(rank), p = static_cast<std::size_t>(ranks);
  const std::size_t begin = n * r / p, end = n * (r + 1) / p;
  std::vector<std::uint32_t> keep(end - begin);
  std::iota(keep.begin(), keep.end(), static_cast<std::uint32_t>(begin));
  std::size_t id_bound = 0;
  for (auto id : whole.particles.id) id_bound = std::max<std::size_t>(id_bound, std::size_t{id} + 1);
  std::vector<std::uint8_t> in_block(id_bound, 0);
  for (auto k : keep) in_block[whole.particles.id[k]] = 1;
  whole.particles.permute(keep);
  for (auto* v : {&whole.x0, &whole.y0, &whole.z0}) {
    std::vector<double> kept(v->begin() + static_cast<std::ptrdiff_t>(begin), v->begin() + static_cast<std::ptrdiff_t>(end));
    v->swap(kept);
  }
  // Every entry that names a pebble of the block goes with it (migration passes it on with the
  // pebble, so every rank ends with every entry of its pebbles).
  HistoryEntries all, mine;
  append_entries(*whole.pending_history, all);
  const auto named = [&](double id) { const auto k = static_cast<std::size_t>(id); return k < id_bound && in_block[k]; };
  for (std::size_t e = 0; e < all.pairs.size(); e += kHistoryRecord)
    if (named(all.pairs[e]) || named(all.pairs[e + 1]))
      mine.pairs.insert(mine.pairs.end(), all.pairs.begin() + static_cast<std::ptrdiff_t>(e),
                        all.pairs.begin() + static_cast<std::ptrdiff_t>(e + kHistoryRecord));
  for (std::size_t e = 0; e < all.walls.size(); e += kHistoryRecord)
    if (named(all.walls[e]))
      mine.walls.insert(mine.walls.end(), all.walls.begin() + static_cast<std::ptrdiff_t>(e),
                        all.walls.begin() + static_cast<std::ptrdiff_t>(e + kHistoryRecord));
  whole.pending_history = snapshot_from_entries(mine, id_bound);
  whole.force_rebuild = false;
  return whole;
}

dem::SimulationState gather_state(const dem::SimulationState& local) {
  const dem::ParticleStore& s = local.particles;
  const std::size_t n = s.size();
  const bool have_reference = local.x0.size() == n;
  std::vector<double> pebbles;
  pebbles.reserve(n * kPebbleRecord);
  for (std::size_t i = 0; i < n; ++i)
    pack_pebble(s, i, have_reference ? &local.x0 : nullptr, have_reference ? &local.y0 : nullptr,
                have_reference ? &local.z0 : nullptr, pebbles);
  HistoryEntries history;
  append_entries(local.pending_history ? *local.pending_history : dem::take_history_snapshot(s, local.pairs, local.wall_contacts),
                 history);
  const auto all_pebbles = gather_on_root(pebbles);
  const auto all_pairs = gather_on_root(history.pairs);
  const auto all_walls = gather_on_root(history.walls);

  dem::SimulationState out;
  if (my_rank() != 0) return out;
  // Pebbles by id, each once.
  const std::size_t count = all_pebbles.size() / kPebbleRecord;
  std::vector<std::size_t> order(count);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return all_pebbles[a * kPebbleRecord] < all_pebbles[b * kPebbleRecord]; });
  std::size_t id_bound = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double* r = &all_pebbles[order[k] * kPebbleRecord];
    if (k > 0 && r[0] == all_pebbles[order[k - 1] * kPebbleRecord]) continue;
    unpack_pebble(r, out.particles, &out.x0, &out.y0, &out.z0);
    id_bound = std::max<std::size_t>(id_bound, static_cast<std::size_t>(r[0]) + 1);
  }
  if (!have_reference) out.x0.clear(), out.y0.clear(), out.z0.clear();
  HistoryEntries merged{all_pairs, all_walls};
  out.pending_history = snapshot_from_entries(merged, id_bound);
  out.domain = local.domain;
  out.walls = local.walls;
  out.settings = local.settings;
  out.wall_loads = local.wall_loads;  // summed over ranks already
  out.wall_offset0 = local.wall_offset0;
  out.length0 = local.length0;
  out.max_displacement2 = local.max_displacement2;  // the maximum over ranks already
  out.affine_closing_m = local.affine_closing_m, out.list_reach_m = local.list_reach_m;  // the same on every rank
  out.force_rebuild = true;
  out.time = local.time;
  out.steps = local.steps;
  out.rebuilds = local.rebuilds;
  out.times = local.times;
  return out;
}

std::vector<analysis::ContactRecord> gather_contacts(const std::vector<analysis::ContactRecord>& local) {
  // As doubles (ids and wall indices are exact in a double), 8 a record.
  constexpr std::size_t kPer = 8;
  std::vector<double> numbers;
  numbers.reserve(kPer * local.size());
  for (const auto& c : local)
    numbers.insert(numbers.end(), {static_cast<double>(c.i), static_cast<double>(c.wall), static_cast<double>(c.j), c.normal_force_N,
                                   c.tangential_force_N, c.overlap_m, c.E_star_Pa, c.R_star_m});
  const auto all_numbers = gather_on_root(numbers);
  std::vector<analysis::ContactRecord> out;
  out.reserve(all_numbers.size() / kPer);
  for (std::size_t k = 0; k + kPer <= all_numbers.size(); k += kPer) {
    analysis::ContactRecord c;
    c.i = static_cast<std::uint32_t>(all_numbers[k]);
    c.wall = static_cast<std::uint32_t>(all_numbers[k + 1]);
    c.j = static_cast<std::int64_t>(all_numbers[k + 2]);
    c.normal_force_N = all_numbers[k + 3], c.tangential_force_N = all_numbers[k + 4], c.overlap_m = all_numbers[k + 5];
    c.E_star_Pa = all_numbers[k + 6], c.R_star_m = all_numbers[k + 7];
    out.push_back(c);
  }
  analysis::sort_contact_records(out);
  return out;
}

}  // namespace pebbledem::parallel
