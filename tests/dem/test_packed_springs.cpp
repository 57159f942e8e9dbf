// The block undo's packed springs (dem/packed_springs.h): the set springs back to the bit, in
// whatever order a block saved its slabs' ranges, and every other spring zero.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "dem/contact_list.h"
#include "dem/packed_springs.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace dem_packed_springs_test {
using namespace pebbledem;

// 300 pairs: every third apart (spring zero), one with a spring of -0.0 in one component only
// (which a block must give back as it was: the plain step reads its sign bit), the others set.
dem::PairContacts list_of_springs() {
  dem::PairContacts pairs;
  pairs.resize(300, false);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (k % 3 == 0) continue;
    pairs.shear_x[k] = 1e-6 * static_cast<double>(k) + 1e-9;
    pairs.shear_y[k] = -2e-7 * static_cast<double>(k);
    pairs.shear_z[k] = 3e-8 / static_cast<double>(k);
  }
  pairs.shear_x[150] = 0.0, pairs.shear_y[150] = -0.0, pairs.shear_z[150] = 0.0;
  return pairs;
}

bool same_bits(const dem::PairContacts& a, const dem::PairContacts& b) {
  for (auto m : {&dem::PairContacts::shear_x, &dem::PairContacts::shear_y, &dem::PairContacts::shear_z})
    if ((a.*m).size() != (b.*m).size() || std::memcmp((a.*m).data(), (b.*m).data(), (a.*m).size() * sizeof(double)) != 0)
      return false;
  return true;
}

TEST(PackedSprings, RangesSavedOutOfOrderComeBackToTheBitAndTheRestZero) {
  const dem::PairContacts saved = list_of_springs();
  dem::PackedSprings packed;
  packed.start(saved.size());
  // A block's wavefront reaches slabs in its schedule's order; ranges that do not start at a
  // multiple of 64 share words of the bits.
  packed.save(saved, 170, 300);
  packed.save(saved, 0, 37);
  packed.save(saved, 37, 170);
  EXPECT_EQ(packed.size(), 201u);  // 200 set, and the pair whose only set bit is -0.0's sign

  dem::PairContacts later = saved;  // the block has moved every spring on
  for (std::size_t k = 0; k < later.size(); ++k) later.shear_x[k] += 1.0, later.shear_y[k] = 5.0;
  packed.restore(later);
  EXPECT_TRUE(same_bits(later, saved));
  EXPECT_TRUE(std::signbit(later.shear_y[150]));
}

TEST(PackedSprings, StartingAgainForgetsTheLastBlockAndAWrongListIsRefused) {
  const dem::PairContacts saved = list_of_springs();
  dem::PackedSprings packed;
  packed.start(saved.size());
  packed.save(saved, 0, 300);
  packed.start(saved.size());
  packed.save(saved, 0, 10);  // this block's own copy: pairs 10 and on were not saved again
  dem::PairContacts later = saved;
  packed.restore(later);
  for (std::size_t k = 0; k < 10; ++k) EXPECT_EQ(later.shear_x[k], saved.shear_x[k]) << k;
  for (std::size_t k = 10; k < 300; ++k) EXPECT_EQ(later.shear_x[k], 0.0) << k;
  EXPECT_EQ(packed.size(), 6u);  // pairs 1, 2, 4, 5, 7 and 8

  dem::PairContacts other;
  other.resize(299, false);
  EXPECT_THROW(packed.restore(other), std::logic_error);
  EXPECT_THROW(packed.save(saved, 290, 301), std::logic_error);
  packed.release();
  EXPECT_EQ(packed.capacity(), 0u);
}

// The wall contacts' springs go through the same packing (BlockUndo::wall_springs): saved in two
// ranges out of order, they come back to the bit and the unset ones zero.
TEST(PackedSprings, WallContactsSpringsComeBackToTheBit) {
  dem::WallContacts saved;
  saved.resize(100, false);
  for (std::size_t k = 0; k < saved.size(); k += 2) saved.shear_x[k] = 1e-7 * static_cast<double>(k + 1), saved.shear_z[k] = -3e-9;
  dem::PackedSprings packed;
  packed.start(saved.size());
  packed.save(saved, 40, 100);
  packed.save(saved, 0, 40);
  EXPECT_EQ(packed.size(), 50u);
  dem::WallContacts later = saved;
  for (std::size_t k = 0; k < later.size(); ++k) later.shear_x[k] = 2.0, later.shear_y[k] = -1.0;
  packed.restore(later);
  for (std::size_t k = 0; k < saved.size(); ++k) {
    EXPECT_EQ(std::memcmp(&later.shear_x[k], &saved.shear_x[k], sizeof(double)), 0) << k;
    EXPECT_EQ(later.shear_y[k], 0.0) << k;
    EXPECT_EQ(std::memcmp(&later.shear_z[k], &saved.shear_z[k], sizeof(double)), 0) << k;
  }
}

}  // namespace dem_packed_springs_test
}  // namespace
