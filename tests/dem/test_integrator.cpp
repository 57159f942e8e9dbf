// The look-ahead's fused update (dem/integrator.h, kick_then_kick_drift) against the two passes it
// replaces, kick then kick_drift, on one store: the same bits, with the forces and torques read
// from the sums' block (PebbleLoads at p - begin) and never from the store.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "dem/integrator.h"
#include "dem/particles.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace dem_integrator_test {
using namespace pebbledem;

// n pebbles with random positions, velocities, spins, forces and torques (and so different masses
// and inertias through their radii).
dem::ParticleStore random_store(std::size_t n) {
  stats::RandomStream rng(7);
  dem::ParticleStore s;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = s.add({rng.uniform(0, 0.01), rng.uniform(0, 0.01), rng.uniform(0, 0.01)}, rng.uniform(2.4e-4, 2.6e-4),
                                3440, 90e9, 0.24);
    s.vx[k] = rng.uniform(-0.1, 0.1), s.vy[k] = rng.uniform(-0.1, 0.1), s.vz[k] = rng.uniform(-0.1, 0.1);
    s.wx[k] = rng.uniform(-50, 50), s.wy[k] = rng.uniform(-50, 50), s.wz[k] = rng.uniform(-50, 50);
    s.fx[k] = rng.uniform(-1, 1), s.fy[k] = rng.uniform(-1, 1), s.fz[k] = rng.uniform(-1, 1);
    s.tx[k] = rng.uniform(-1e-4, 1e-4), s.ty[k] = rng.uniform(-1e-4, 1e-4), s.tz[k] = rng.uniform(-1e-4, 1e-4);
  }
  return s;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Integrator, TheFusedKicksAndDriftGiveThePassesBitsReadingTheForcesFromTheBlock) {
  const std::size_t n = 150;
  const double kick_dt = 4.41e-8, dt = 4.41e-8;
  const dem::ParticleStore start = random_store(n);
  // x0: the positions a little before (the reference of the last list build).
  std::vector<double> x0(start.x), y0(start.y), z0(start.z);
  for (std::size_t i = 0; i < n; ++i) x0[i] -= 1e-7 * static_cast<double>(i % 7), z0[i] += 3e-8 * static_cast<double>(i % 5);

  // The two passes: this step's second half kick, then the next step's kick and drift.
  dem::ParticleStore passes = start;
  dem::kick(passes, kick_dt);
  const double passes_max_d2 = dem::kick_drift(passes, dt, x0, y0, z0, 0.0);

  // The fused form over blocks of the sums' size and an odd one, each block's loads copied out and
  // the store's made NaN: a read of the store's instead of the block's would show.
  dem::ParticleStore fused = start;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (auto* v : {&fused.fx, &fused.fy, &fused.fz, &fused.tx, &fused.ty, &fused.tz}) std::fill(v->begin(), v->end(), nan);
  double fused_max_d2 = 0, check = 0;
  const std::size_t cuts[] = {0, 37, 101, n};
  for (std::size_t c = 0; c + 1 < std::size(cuts); ++c) {
    const std::size_t b = cuts[c], e = cuts[c + 1];
    std::vector<double> block[6];
    for (std::size_t p = b; p < e; ++p) {
      block[0].push_back(start.fx[p]), block[1].push_back(start.fy[p]), block[2].push_back(start.fz[p]);
      block[3].push_back(start.tx[p]), block[4].push_back(start.ty[p]), block[5].push_back(start.tz[p]);
    }
    const dem::PebbleLoads loads{block[0].data(), block[1].data(), block[2].data(), block[3].data(), block[4].data(), block[5].data()};
    fused_max_d2 = dem::kick_then_kick_drift(b, e, fused, loads, 0.5 * kick_dt, dt, x0.data(), y0.data(), z0.data(), fused_max_d2, check);
  }

  EXPECT_TRUE(std::isfinite(check));
  EXPECT_TRUE(same_bits(fused_max_d2, passes_max_d2)) << fused_max_d2 << " against " << passes_max_d2;
  EXPECT_GT(passes_max_d2, 0.0);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (const auto member : {&dem::ParticleStore::x, &dem::ParticleStore::y, &dem::ParticleStore::z, &dem::ParticleStore::vx,
                              &dem::ParticleStore::vy, &dem::ParticleStore::vz, &dem::ParticleStore::wx, &dem::ParticleStore::wy,
                              &dem::ParticleStore::wz})
      differing += !same_bits((fused.*member)[i], (passes.*member)[i]);
  EXPECT_EQ(differing, 0u) << "of " << 9 * n << " positions, velocities and spins";
  // The store's forces stay as they were (NaN here): a step that looks ahead does not write them.
  EXPECT_TRUE(std::isnan(fused.fx[0]) && std::isnan(fused.tz[n - 1]));
}

TEST(Integrator, TheFusedCheckIsNotFiniteForANonFiniteForceInTheBlock) {
  dem::ParticleStore s = random_store(20);
  std::vector<double> x0(s.x), y0(s.y), z0(s.z);
  std::vector<double> f(20, 0.0), t(20, 0.0);
  f[13] = std::numeric_limits<double>::infinity();
  const dem::PebbleLoads loads{f.data(), t.data(), t.data(), t.data(), t.data(), t.data()};
  double check = 0;
  dem::kick_then_kick_drift(0, 20, s, loads, 1e-8, 1e-8, x0.data(), y0.data(), z0.data(), 0.0, check);
  EXPECT_FALSE(std::isfinite(check));
}

}  // namespace dem_integrator_test
}  // namespace
