// Determinism: the same scene on 1, 2 and 3 OpenMP threads gives bit-identical pebble states,
// contact forces and wall loads after 3,000 steps with many contacts, neighbour rebuilds and
// spatial re-sorts. The engine computes each contact once, stores it, and gathers per pebble in
// a fixed order; the Verlet list is concatenated in thread order. Any reduction or list that
// depends on the thread schedule (an atomic add, a per-thread partial sum, a list in completion
// order) breaks this at the first contact.
//
// Scene: 512 pebbles in a closed box (bottom, top and two side walls in x), periodic in y,
// gravity (50 m/s2, to form a bed within the run), friction 0.2, e 0.5, a dense jittered lattice
// with random velocities (0.1 m/s) and spins; soft pebbles (E ~100 MPa, R ~0.5 mm, each its own)
// so that 3,000 steps of 2 us collapse the lattice into a bed: ~200 touching pairs at the end,
// tens of neighbour rebuilds and a re-sort every 4th. A second run with rolling resistance
// covers its arrays too. Since the dynamics is chaotic, one differing bit anywhere in the run
// would have grown into a visible difference by the end.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "dem/simulation_state.h"
#include "dem_test_scenes.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_determinism_test {

using namespace pebbledem;
using namespace pebbledem::scenes;
using dem::Vec3;

namespace {

constexpr double kR = 0.5e-3;

struct State {
  std::vector<double> values;  // per id: x, y, z, v, w, f, t; then wall loads; then contact sums
  std::uint64_t rebuilds = 0;
  std::size_t max_touching = 0;  // touching pairs, the most at once (sampled every 10 steps)
  std::uint64_t drifted = 0;     // steps that drifted ahead
};

// look_ahead: every step but the last drifts ahead (dem::Simulation::StepEnd::next_drifted).
State run(int threads, double rolling_friction, bool look_ahead = false) {
  const ScopedThreads scoped(threads);
  // A dense jittered lattice, 8 x 8 x 8 at 2.05 R spacing (packing fraction 0.45), radii
  // 0.9-1.0 R and moduli 80-120 MPa per pebble, random velocities and spins: collisions start
  // within ~40 steps and a few hundred contacts stay closed.
  const int side = 8;
  const double spacing = 2.05 * kR, Lx = side * spacing, Ly = side * spacing, H = 1.05 * side * spacing;
  stats::RandomStream rng(99);
  dem::ParticleStore p;
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        const Vec3 c{(i + 0.5) * spacing + rng.uniform(-0.02, 0.02) * kR, (j + 0.5) * spacing + rng.uniform(-0.02, 0.02) * kR,
                     (k + 0.5) * spacing + rng.uniform(-0.02, 0.02) * kR};
        const std::size_t n = p.add(c, kR * rng.uniform(0.9, 1.0), 2400, rng.uniform(0.8e8, 1.2e8), 0.24);
        set_velocity(p, n, {rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)});
        set_spin(p, n, {rng.uniform(-100, 100), rng.uniform(-100, 100), rng.uniform(-100, 100)});
      }
  dem::Domain domain;
  domain.lo = {0, 0, 0}, domain.hi = {Lx, Ly, H}, domain.periodic = {false, true, false};
  std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.27, 0.2, true},
                                    {"x_low", {1, 0, 0}, 0.0, 0.0, 220e9, 0.27, 0.2, true},
                                    {"x_high", {-1, 0, 0}, -Lx, 0.0, 220e9, 0.27, 0.2, true},
                                    {"top", {0, 0, -1}, -H, 0.0, 220e9, 0.27, 0.2, true}};
  SceneOptions o;
  o.friction = 0.2, o.restitution = 0.5, o.gravity_z = -50.0, o.timestep_s = 2e-6, o.skin_m = 0.1 * kR;
  o.rolling_friction = rolling_friction;
  auto sim = make_scene(std::move(p), std::move(walls), o, domain);
  sim.settings().sort_every_rebuilds = 4;
  State out;
  for (int k = 1; k <= 3000; ++k) {
    sim.step(look_ahead && k < 3000 ? dem::Simulation::StepEnd::next_drifted : dem::Simulation::StepEnd::settled);
    out.drifted += sim.drifted_ahead();
    if (k % 10 == 0) {  // the contacts of the step just taken: readable after a look-ahead too
      std::size_t touching = 0;
      for (double overlap : sim.pair_contacts().overlap) touching += overlap > 0.0;
      out.max_touching = std::max(out.max_touching, touching);
    }
  }
  const auto& s = sim.particles();
  std::vector<std::size_t> at(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) at[s.id[i]] = i;
  for (std::size_t id = 0; id < s.size(); ++id) {
    const std::size_t i = at[id];
    for (const auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz, &s.fx, &s.fy, &s.fz, &s.tx,
                          &s.ty, &s.tz})
      out.values.push_back((*v)[i]);
  }
  for (const auto& load : sim.wall_loads()) out.values.push_back(load.normal);
  for (const auto& shear : sim.wall_shear_loads()) out.values.insert(out.values.end(), {shear.x, shear.y, shear.z});
  out.rebuilds = sim.rebuild_count();
  return out;
}

void expect_bitwise_equal(const State& a, const State& b, const char* what) {
  ASSERT_EQ(a.values.size(), b.values.size()) << what;
  std::size_t differing = 0;
  for (std::size_t k = 0; k < a.values.size(); ++k)
    differing += std::memcmp(&a.values[k], &b.values[k], sizeof(double)) != 0;
  EXPECT_EQ(differing, 0u) << what << ": " << differing << " of " << a.values.size() << " values differ";
}

}  // namespace

TEST(Determinism, ThreadCountDoesNotChangeResults) {
  for (double rolling : {0.0, 0.05}) {
    const State one = run(1, rolling), two = run(2, rolling);
    std::printf("[ measured ] rolling %.2f: %llu rebuilds, up to %zu touching pairs; 1 vs 2 (vs 3) threads "
                "compared on %zu values\n",
                rolling, static_cast<unsigned long long>(one.rebuilds), one.max_touching, one.values.size());
    EXPECT_GE(one.rebuilds, 30u);
    EXPECT_GE(one.max_touching, 150u);
    expect_bitwise_equal(one, two, "1 vs 2 threads");
    if (rolling == 0.0) expect_bitwise_equal(one, run(3, rolling), "1 vs 3 threads");  // uneven blocks
  }
}

// The look-ahead (the next step's first half kick and drift done with this step's sums, a block of
// pebbles at a time) is the same arithmetic in the same order: the same bits as plain steps, on
// 1 and 2 threads, through the rebuilds and re-sorts of this scene (a stale rebuild reference,
// a wrong step length or a kick from the wrong forces would differ at once).
TEST(Determinism, LookAheadDoesNotChangeResults) {
  for (double rolling : {0.0, 0.05}) {
    const State plain = run(1, rolling);
    const State ahead = run(1, rolling, true), ahead_two = run(2, rolling, true);
    EXPECT_EQ(plain.drifted, 0u);
    EXPECT_EQ(ahead.drifted, 2999u);  // all but the last (PEBBLEDEM_NO_LOOK_AHEAD unset)
    EXPECT_EQ(ahead.rebuilds, plain.rebuilds);
    expect_bitwise_equal(plain, ahead, "plain vs look-ahead steps");
    expect_bitwise_equal(plain, ahead_two, "plain steps vs look-ahead on 2 threads");
  }
}

// Between a look-ahead step and the next the pebbles are half a step on: whatever would read or
// change them as a settled state refuses, and so does a step of another length.
TEST(Determinism, LookAheadRefusesWhatNeedsTheSettledState) {
  dem::ParticleStore p;
  p.add({2e-3, 2e-3, 0.6e-3}, kR, 2400, 1e8, 0.24);
  dem::Domain domain;
  domain.lo = {0, 0, 0}, domain.hi = {4e-3, 4e-3, 4e-3}, domain.periodic = {true, true, false};
  std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.27, 0.2, true}};
  SceneOptions o;
  o.gravity_z = -9.81, o.timestep_s = 1e-6;
  auto sim = make_scene(std::move(p), std::move(walls), o, domain);
  sim.step(dem::Simulation::StepEnd::next_drifted);
  ASSERT_TRUE(sim.drifted_ahead());
  dem::SimulationState state;
  EXPECT_THROW(sim.save_state(state), std::logic_error);
  EXPECT_THROW(sim.recompute_forces(), std::logic_error);
  EXPECT_THROW(sim.remove_particles({false}), std::logic_error);
  EXPECT_THROW(sim.rescale_periodic_axis(0, 4.2e-3), std::logic_error);
  sim.settings().timestep_s = 0.5e-6;
  EXPECT_THROW(sim.step(), std::logic_error);
  sim.settings().timestep_s = 1e-6;
  sim.step();
  EXPECT_FALSE(sim.drifted_ahead());
  EXPECT_NO_THROW(sim.save_state(state));
}

}  // namespace validation_determinism_test
}  // namespace
