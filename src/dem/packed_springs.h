#pragma once
// The tangential springs of a time block's start, as its undo keeps them (dem/simulation.h,
// BlockUndo), for the pairs and for the wall contacts alike: one bit a contact for whether its
// spring was set (not zero in any bit: -0.0 counts), and the set springs' values packed in the
// order their ranges of the list were saved. A block saves a slab's contacts as the wavefront
// first reaches the slab, so the ranges come in the schedule's order, not necessarily the list's;
// restore walks them in the order they were saved.
//
// Why bits rather than a pair index beside each value: 24 B a set spring instead of 28, and a bit
// for every listed pair. At the paper's 6 MPa some 3.6 springs a pebble are set, so up to 14 B a
// pebble less in a block; the 512,000-pebble run to 6 MPa measured 4 B less at its peak (976 ->
// 972 B), and smaller beds no change beyond the run-to-run noise (docs/performance.md, "A run's
// memory, session 29").
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/contact_list.h"

namespace pebbledem::dem {

class PackedSprings {
 public:
  // Starts a block's copy of a list of `contacts` contacts: no range saved, every bit clear, the
  // values' room kept.
  void start(std::size_t contacts);
  // Room for `springs` set springs' values, taken at once (nothing is copied while none is saved).
  void reserve(std::size_t springs) { values_.reserve(3 * springs); }
  // Saves the springs of contacts [begin, end) of `contacts` (PairContacts or WallContacts): a
  // range not saved since start().
  template <class Contacts>
  void save(const Contacts& contacts, std::size_t begin, std::size_t end);
  // Every spring of `contacts` back as saved: those of the saved ranges' set contacts as they
  // were, all others zero.
  template <class Contacts>
  void restore(Contacts& contacts) const;
  // The set springs saved, and the room for them.
  std::size_t size() const { return values_.size() / 3; }
  std::size_t capacity() const { return values_.capacity() / 3; }
  // Gives every buffer back.
  void release();

 private:
  std::size_t contacts_ = 0;         // the list's length at start()
  std::vector<std::uint64_t> set_;   // bit k of word k / 64: contact k's spring was set
  std::vector<std::uint32_t> runs_;  // the saved ranges, begin and end, in the order saved
  std::vector<double> values_;       // the set springs, x y z side by side, range by range
};

}  // namespace pebbledem::dem
