// Validation 13: the Verlet criterion under an affine rescale of a periodic axis with a remapped
// reference (dem::Simulation::rescale_periodic_axis(axis, length, true), [pack]
// affine_neighbor_reference). 300 pebbles at rest (R 0.25 mm, Li4SiO4, frictionless, e 0.1)
// between a bottom and a top wall, periodic in x and y; y shrinks from 30 R to 18 R over 20,000
// steps (packing fraction 0.29 to 0.48, up to 463 touching pairs), as the packing's compaction does:
// - every touching pair is in the list at every 20th step: the touching pairs of a brute-force
//   scan (minimum image) equal the list's pairs with an overlap, for the remapped reference and for
//   the plain one. Without the strain term in the criterion the remapped run misses contacts
//   (checked: 64 rebuilds, and the counts differ);
// - the remapped reference rebuilds far less often: measured 86 against 501 (the plain one counts
//   the whole change of the period, 12 R, against a 0.05 R skin); asserted under a quarter.
#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "dem_test_scenes.h"
#include "scenario/packing.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_affine_rescale_test {

using namespace pebbledem;
using namespace pebbledem::scenes;

namespace {

constexpr double kR = 0.25e-3;

dem::Simulation make_box() {
  dem::ParticleStore p;
  const double lo[3] = {0, 0, 0}, hi[3] = {12 * kR, 30 * kR, 12 * kR};
  stats::RandomStream positions(11, 2);
  scenario::insert_without_overlap(p, std::vector<double>(300, kR), lo, hi, true, true, positions);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.density[i] = 2400, p.youngs_modulus[i] = 90e9, p.poisson_ratio[i] = 0.24;
    p.refresh_derived(i);
  }
  dem::Domain domain;
  domain.lo = {0, 0, -kR}, domain.hi = {12 * kR, 30 * kR, 13 * kR}, domain.periodic = {true, true, false};
  std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.27, 0.0, true},
                                    {"top", {0, 0, -1}, -12 * kR, 0.0, 220e9, 0.27, 0.0, true}};
  SceneOptions o;
  o.restitution = 0.1, o.timestep_s = 2e-8, o.skin_m = 0.05 * kR;
  return make_scene(std::move(p), std::move(walls), o, domain);
}

// Touching pairs by brute force, minimum image along x and y.
std::size_t touching_pairs(const dem::Simulation& sim) {
  const auto& s = sim.particles();
  const double Lx = sim.domain().length(0), Ly = sim.domain().length(1);
  std::size_t count = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
      const double dz = s.z[i] - s.z[j];
      dx -= Lx * std::round(dx / Lx), dy -= Ly * std::round(dy / Ly);
      const double reach = s.radius[i] + s.radius[j];
      count += dx * dx + dy * dy + dz * dz < reach * reach;
    }
  return count;
}

std::size_t listed_touching_pairs(const dem::Simulation& sim) {
  std::size_t count = 0;
  for (double overlap : sim.pair_contacts().overlap) count += overlap > 0;
  return count;
}

struct Shrink {
  std::uint64_t rebuilds = 0;
  std::size_t checks = 0, mismatches = 0, most_touching = 0;
};

Shrink shrink(bool affine_reference) {
  dem::Simulation sim = make_box();
  const double y_start = 30 * kR, y_end = 18 * kR;
  const int steps = 20000;
  Shrink out;
  const std::uint64_t rebuilds_before = sim.rebuild_count();
  for (int k = 1; k <= steps; ++k) {
    sim.rescale_periodic_axis(1, y_start + (y_end - y_start) * k / steps, affine_reference);
    sim.step();
    if (k % 20 == 0) {
      const std::size_t brute = touching_pairs(sim), listed = listed_touching_pairs(sim);
      ++out.checks;
      out.mismatches += brute != listed;
      out.most_touching = std::max(out.most_touching, brute);
    }
  }
  out.rebuilds = sim.rebuild_count() - rebuilds_before;
  return out;
}

}  // namespace

TEST(AffineRescale, EveryTouchingPairIsListedWithFarFewerRebuilds) {
  const ScopedThreads one_thread(1);
  const Shrink plain = shrink(false), remapped = shrink(true);
  std::printf("[ measured ] rebuilds %llu (remapped reference) against %llu (plain); up to %zu touching pairs\n",
              static_cast<unsigned long long>(remapped.rebuilds), static_cast<unsigned long long>(plain.rebuilds),
              remapped.most_touching);
  EXPECT_EQ(plain.mismatches, 0u) << "of " << plain.checks;
  EXPECT_EQ(remapped.mismatches, 0u) << "of " << remapped.checks;
  EXPECT_GT(remapped.most_touching, 5u);
  EXPECT_LT(4 * remapped.rebuilds, plain.rebuilds);
}

TEST(AffineRescale, IsRefusedAlongAnAxisAWallFaces) {
  dem::Simulation sim = make_box();
  sim.step();
  EXPECT_THROW(sim.rescale_periodic_axis(2, 12 * kR, true), pebbledem::SimulationError);
}

}  // namespace validation_affine_rescale_test
}  // namespace
