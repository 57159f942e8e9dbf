#include "dem/gather_table.h"

#include <algorithm>
#include <cstddef>

#include "common/vector_capacity.h"

namespace pebbledem::dem {

void build_gather_table(const ParticleStore& s, PairContacts& pairs) {
  const std::size_t n = s.size(), total = pairs.size();
  // Runs of equal `first`, each sorted by the partner's id (then by entry: ids are distinct).
  std::vector<std::uint64_t> keyed(total);
  for (std::size_t k = 0; k < total; ++k) keyed[k] = (static_cast<std::uint64_t>(s.pebble_id(pairs.second[k])) << 32) | pairs.second[k];
  for (std::size_t begin = 0; begin < total;) {
    std::size_t end = begin + 1;
    while (end < total && pairs.first[end] == pairs.first[begin]) ++end;
    std::sort(keyed.begin() + static_cast<std::ptrdiff_t>(begin), keyed.begin() + static_cast<std::ptrdiff_t>(end));
    for (std::size_t k = begin; k < end; ++k) pairs.second[k] = static_cast<std::uint32_t>(keyed[k]);
    begin = end;
  }
  // Gather lists: the pairs whose second is local, by that pebble, sorted by the first's id.
  std::vector<std::uint32_t>& start = pairs.gather_start;
  start.assign(n + 1, 0);
  for (std::size_t k = 0; k < total; ++k)
    if (const std::uint32_t o = s.owner[pairs.second[k]]; o < n) ++start[o + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  keyed.resize(start[n]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < total; ++k)
    if (const std::uint32_t o = s.owner[pairs.second[k]]; o < n)
      keyed[fill[o]++] = (static_cast<std::uint64_t>(s.pebble_id(pairs.first[k])) << 32) | k;
  resize_with_headroom(pairs.gather_index, keyed.size());
  const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static, 1024)
  for (std::ptrdiff_t pp = 0; pp < count; ++pp) {
    const auto p = static_cast<std::size_t>(pp);
    const auto begin = keyed.begin() + start[p], end = keyed.begin() + start[p + 1];
    std::sort(begin, end);  // a handful of entries
    for (auto it = begin; it != end; ++it) pairs.gather_index[static_cast<std::size_t>(it - keyed.begin())] = static_cast<std::uint32_t>(*it);
  }
}

}  // namespace pebbledem::dem
