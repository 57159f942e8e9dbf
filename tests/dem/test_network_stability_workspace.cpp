// The network check's workspace (dem/network_stability.h): a small bed keeps its buffers between
// checks (fresh ones cost a fifth of a check in page faults), a large one gives them back after
// each check, however few of its contacts touch, so that they do not sit under the rest of its
// run's peaks. The estimate is the same either way, to the bit.
#include <gtest/gtest.h>

#include <omp.h>

#include "dem/network_stability.h"
#include "dem/simulation.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace dem_network_stability_workspace_test {

using namespace pebbledem;

// A periodic simple cubic lattice of the paper's pebbles, `side`^3 of them, each overlapping its
// six neighbours by 0.5 um: three touching pairs a pebble, a light load.
dem::Simulation cubic_lattice(int side) {
  constexpr double R = 0.25e-3, spacing = 2 * R - 0.5e-6;
  dem::ParticleStore p;
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) p.add({(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing}, R, 2400, 90e9, 0.24);
  dem::Domain domain;
  domain.lo = {0, 0, 0}, domain.hi = {side * spacing, side * spacing, side * spacing}, domain.periodic = {true, true, true};
  dem::SimulationSettings settings;
  settings.forces.friction = 0.2;
  settings.forces.gravity_z = 0.0;
  settings.timestep_s = 4e-8;
  settings.skin_m = 0.05 * R;
  return dem::Simulation(std::move(p), domain, {}, settings);
}

struct Checked {
  dem::NetworkStability twice, fresh;
  std::size_t kept_bytes = 0;
};

// Two checks through one workspace, as a compression run makes them, and one without.
Checked check(const dem::Simulation& sim) {
  dem::NetworkStabilityWorkspace workspace;
  const auto estimate = [&](dem::NetworkStabilityWorkspace* w) {
    return dem::estimate_network_stability(sim.particles(), sim.pair_contacts(), sim.wall_contacts(), sim.walls(),
                                           sim.settings().forces, 25, nullptr, w);
  };
  Checked c;
  estimate(&workspace);
  c.twice = estimate(&workspace);
  c.kept_bytes = workspace.bytes();
  c.fresh = estimate(nullptr);
  return c;
}

TEST(NetworkStabilityWorkspace, SmallBedsKeepTheBuffersLargeOnesGiveThemBack) {
  omp_set_num_threads(1);
  // 1,000 pebbles: kept. 27,000 pebbles: some 6 MB of buffers at this load, under the 8 MiB that
  // alone once decided, but a bed of this size gives them back.
  for (const int side : {10, 30}) {
    const dem::Simulation sim = cubic_lattice(side);
    const std::size_t pebbles = sim.particles().size();
    const Checked c = check(sim);
    ASSERT_EQ(c.twice.touching_contacts, 3 * pebbles) << "every pebble touches its six neighbours";
    if (pebbles < 20000) EXPECT_GT(c.kept_bytes, 60 * pebbles) << pebbles << " pebbles";
    else EXPECT_EQ(c.kept_bytes, 0u) << pebbles << " pebbles";
    EXPECT_EQ(c.twice.critical_timestep_s, c.fresh.critical_timestep_s) << pebbles << " pebbles";
    EXPECT_EQ(c.twice.max_angular_frequency_rad_s, c.fresh.max_angular_frequency_rad_s);
  }
}

}  // namespace dem_network_stability_workspace_test
}  // namespace
