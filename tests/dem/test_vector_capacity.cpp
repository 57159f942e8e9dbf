// The per-list arrays' growth (common/vector_capacity.h): an eighth of headroom, not doubling.
#include <gtest/gtest.h>

#include <vector>

#include "common/vector_capacity.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace dem_vector_capacity_test {

TEST(VectorCapacity, AListThatOutgrowsItsArraysGetsAnEighthMoreNotTwice) {
  std::vector<double> v(100'000);
  v.shrink_to_fit();
  pebbledem::resize_with_headroom(v, 101'000);  // std::vector::resize would double to 200,000
  EXPECT_EQ(v.size(), 101'000u);
  EXPECT_EQ(v.capacity(), 101'000u + 101'000u / 8);
  const double* kept = v.data();
  pebbledem::resize_with_headroom(v, 110'000);  // within the headroom: no reallocation
  EXPECT_EQ(v.data(), kept);
  pebbledem::resize_with_headroom(v, 50'000);  // a shorter list keeps its room
  EXPECT_EQ(v.capacity(), 101'000u + 101'000u / 8);
}

}  // namespace dem_vector_capacity_test
}  // namespace
