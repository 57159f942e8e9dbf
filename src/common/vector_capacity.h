#pragma once
// Growth of the engine's per-list arrays with an eighth of headroom instead of std::vector's
// doubling. Arrays sized once a list build (the pairs, their material terms, the gather table) or
// once a check (the network check's buffers) grow as a bed settles under load; doubling would leave
// them holding up to twice their size for the rest of the run (docs/performance.md, "Memory").
#include <cstddef>
#include <vector>

namespace pebbledem {

// Room for `count` values and an eighth more when `v` has less.
template <class T>
void reserve_with_headroom(std::vector<T>& v, std::size_t count) {
  if (v.capacity() < count) v.reserve(count + count / 8);
}

// resize(count) within that room.
template <class T>
void resize_with_headroom(std::vector<T>& v, std::size_t count) {
  reserve_with_headroom(v, count);
  v.resize(count);
}

}  // namespace pebbledem
