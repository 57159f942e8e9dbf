#include <gtest/gtest.h>

#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace stats_random_stream_test {

using pebbledem::stats::RandomStream;

TEST(RandomStream, SameSeedSameStreamDifferentStreamsDiffer) {
  RandomStream a(42), b(42), c(42, 1);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    EXPECT_NE(x, c.next_u64());
  }
}

TEST(RandomStream, UniformAndNormalMoments) {
  // 1e5 samples: the mean of U(0,1) is 0.5 +- 0.0009 (sd/sqrt(n)); 5 sigma tolerances.
  RandomStream r(7);
  const int n = 100000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double z = r.normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 5 * 0.2887 / std::sqrt(n));
  EXPECT_NEAR(sn / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sn2 / n, 1.0, 5 * std::sqrt(2.0 / n));
}

TEST(RandomStream, StateRoundTrips) {
  RandomStream r(3);
  r.next_u64();
  const auto saved = r.state();
  const auto expected = r.next_u64();
  RandomStream s(999);
  s.set_state(saved);
  EXPECT_EQ(s.next_u64(), expected);
}

}  // namespace stats_random_stream_test
}  // namespace
