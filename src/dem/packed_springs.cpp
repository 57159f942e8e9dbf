#include "dem/packed_springs.h"

#include <algorithm>
#include <bit>
#include <stdexcept>

#include "common/vector_capacity.h"

namespace pebbledem::dem {

void PackedSprings::start(std::size_t contacts) {
  contacts_ = contacts;
  set_.assign((contacts + 63) / 64, 0);
  runs_.clear();
  values_.clear();
}

template <class Contacts>
void PackedSprings::save(const Contacts& contacts, std::size_t begin, std::size_t end) {
  if (end < begin || end > contacts.size() || contacts.size() != contacts_)
    throw std::logic_error("PackedSprings::save: a range outside the list it was started for");
  const double *sx = contacts.shear_x.data(), *sy = contacts.shear_y.data(), *sz = contacts.shear_z.data();
  const auto set = [&](std::size_t k) {
    return (std::bit_cast<std::uint64_t>(sx[k]) | std::bit_cast<std::uint64_t>(sy[k]) | std::bit_cast<std::uint64_t>(sz[k])) != 0;
  };
  std::size_t count = 0;
  for (std::size_t k = begin; k < end; ++k) count += set(k);
  const std::size_t at = values_.size();
  resize_with_headroom(values_, at + 3 * count);
  double* value = values_.data() + at;
  for (std::size_t k = begin; k < end; ++k) {
    if (!set(k)) continue;
    set_[k / 64] |= std::uint64_t{1} << (k % 64);
    value[0] = sx[k], value[1] = sy[k], value[2] = sz[k], value += 3;
  }
  runs_.push_back(static_cast<std::uint32_t>(begin)), runs_.push_back(static_cast<std::uint32_t>(end));
}

template <class Contacts>
void PackedSprings::restore(Contacts& contacts) const {
  if (contacts.size() != contacts_) throw std::logic_error("PackedSprings::restore: not the list saved");
  for (auto* v : {&contacts.shear_x, &contacts.shear_y, &contacts.shear_z}) std::fill(v->begin(), v->end(), 0.0);
  const double* value = values_.data();
  for (std::size_t r = 0; r < runs_.size(); r += 2)
    for (std::size_t k = runs_[r]; k < runs_[r + 1]; ++k) {
      if (!((set_[k / 64] >> (k % 64)) & 1)) continue;
      contacts.shear_x[k] = value[0], contacts.shear_y[k] = value[1], contacts.shear_z[k] = value[2], value += 3;
    }
}

template void PackedSprings::save(const PairContacts&, std::size_t, std::size_t);
template void PackedSprings::save(const WallContacts&, std::size_t, std::size_t);
template void PackedSprings::restore(PairContacts&) const;
template void PackedSprings::restore(WallContacts&) const;

void PackedSprings::release() {
  std::vector<std::uint64_t>().swap(set_);
  std::vector<std::uint32_t>().swap(runs_);
  std::vector<double>().swap(values_);
  contacts_ = 0;
}

}  // namespace pebbledem::dem
