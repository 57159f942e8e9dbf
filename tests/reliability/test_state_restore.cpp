// Engine-level restart: a Simulation rebuilt from a saved SimulationState continues bit for bit as
// the original, with no forced neighbour rebuild (so taking a state, as a checkpoint does, leaves
// the run unchanged). Scene: a collapsing jittered lattice with friction, rolling resistance,
// periodic y, walls, a re-sort every 4th rebuild: many rebuilds, re-sorts and sticking contacts,
// and the save lands between rebuilds. A single wrong bit would grow, the dynamics being chaotic.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "../validation/dem_test_scenes.h"
#include "dem/simulation_state.h"
#include "stats/random_stream.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace reliability_state_restore_test {

using namespace pebbledem;
using namespace pebbledem::scenes;

namespace {

constexpr double kR = 0.5e-3;

dem::Simulation lattice_scene() {
  const int side = 6;
  const double spacing = 2.05 * kR, L = side * spacing, H = 1.05 * side * spacing;
  stats::RandomStream rng(7);
  dem::ParticleStore p;
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        const dem::Vec3 c{(i + 0.5) * spacing + rng.uniform(-0.02, 0.02) * kR, (j + 0.5) * spacing, (k + 0.5) * spacing};
        const std::size_t n = p.add(c, kR * rng.uniform(0.9, 1.0), 2400, rng.uniform(0.8e8, 1.2e8), 0.24);
        set_velocity(p, n, {rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)});
        set_spin(p, n, {rng.uniform(-100, 100), rng.uniform(-100, 100), rng.uniform(-100, 100)});
      }
  dem::Domain domain;
  domain.lo = {0, 0, 0}, domain.hi = {L, L, H}, domain.periodic = {false, true, false};
  std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.27, 0.2, true},
                                    {"x_low", {1, 0, 0}, 0.0, 0.0, 220e9, 0.27, 0.2, true},
                                    {"x_high", {-1, 0, 0}, -L, 0.0, 220e9, 0.27, 0.2, true},
                                    {"top", {0, 0, -1}, -H, -0.01, 220e9, 0.27, 0.2, true}};
  SceneOptions o;
  o.friction = 0.2, o.restitution = 0.5, o.gravity_z = -50.0, o.timestep_s = 2e-6, o.skin_m = 0.1 * kR;
  o.rolling_friction = 0.05;
  auto sim = make_scene(std::move(p), std::move(walls), o, domain);
  sim.settings().sort_every_rebuilds = 4;
  return sim;
}

// Every pebble's state, the wall loads, time and rebuilds, and (with `lists`) the springs in list order.
std::vector<double> fingerprint(const dem::Simulation& sim, bool lists = true) {
  std::vector<double> out;
  const auto& s = sim.particles();
  for (const auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz})
    out.insert(out.end(), v->begin(), v->begin() + static_cast<std::ptrdiff_t>(s.size()));
  for (const auto* v : {&s.fx, &s.fy, &s.fz, &s.tx, &s.ty, &s.tz}) out.insert(out.end(), v->begin(), v->end());
  for (const auto& load : sim.wall_loads()) out.push_back(load.normal);
  for (const auto& shear : sim.wall_shear_loads()) out.insert(out.end(), {shear.x, shear.y});
  if (lists)
    for (const auto* v : {&sim.pair_contacts().shear_x, &sim.pair_contacts().shear_y, &sim.pair_contacts().shear_z})
      out.insert(out.end(), v->begin(), v->end());
  out.push_back(sim.time());
  out.push_back(static_cast<double>(sim.rebuild_count()));
  return out;
}

// How many values differ in their bits (the fingerprints have the same length).
std::size_t differing_bits(const std::vector<double>& a, const std::vector<double>& b) {
  std::size_t differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) differing += std::memcmp(&a[k], &b[k], sizeof(double)) != 0;
  return differing;
}

}  // namespace

TEST(StateRestore, RestoredSimulationContinuesBitForBit) {
  const ScopedThreads one(1);
  auto original = lattice_scene();
  for (int k = 0; k < 700; ++k) original.step();
  const auto saved = dem::save_state(original);
  const auto rebuilds_at_save = original.rebuild_count();
  EXPECT_TRUE(dem::validate_state(saved, 1000).empty()) << dem::validate_state(saved, 1000);
  for (int k = 0; k < 900; ++k) original.step();

  dem::Simulation restored(saved);
  for (int k = 0; k < 900; ++k) restored.step();
  const auto a = fingerprint(original), b = fingerprint(restored);
  ASSERT_EQ(a.size(), b.size());
  const std::size_t differing = differing_bits(a, b);
  std::printf("[ measured ] %llu rebuilds before the save, %llu after; %zu values compared\n",
              static_cast<unsigned long long>(rebuilds_at_save),
              static_cast<unsigned long long>(original.rebuild_count() - rebuilds_at_save), a.size());
  EXPECT_GE(original.rebuild_count() - rebuilds_at_save, 5u);
  EXPECT_EQ(differing, 0u) << differing << " of " << a.size() << " values differ after the restart";
}

// The form a resume on several ranks starts from (parallel_run.cpp: every rank takes a block of
// it): a serial state with lists made list-free goes on with the same bits (its lists rebuilt
// from the pending springs at once, the rebuild schedule unchanged).
TEST(StateRestore, AStateMadeListFreeContinuesBitForBit) {
  const ScopedThreads one(1);
  auto original = lattice_scene();
  for (int k = 0; k < 700; ++k) original.step();
  auto saved = dem::save_state(original);
  ASSERT_FALSE(dem::is_list_free(saved));
  ASSERT_TRUE(dem::make_list_free(saved));
  EXPECT_TRUE(dem::is_list_free(saved));
  EXPECT_GT(saved.pending_history->pair_other.size(), 5u) << "no springs to carry: the scene does not test it";
  EXPECT_TRUE(dem::validate_state(saved, 1000).empty()) << dem::validate_state(saved, 1000);
  for (int k = 0; k < 900; ++k) original.step();
  dem::Simulation restored(std::move(saved));
  for (int k = 0; k < 900; ++k) restored.step();
  const auto a = fingerprint(original, false), b = fingerprint(restored, false);
  ASSERT_EQ(a.size(), b.size());
  const std::size_t differing = differing_bits(a, b);
  EXPECT_EQ(differing, 0u) << differing << " of " << a.size() << " values differ after the restart";
}

// Every per-pebble array of the two stores, to the bit, and their ids and owners.
void expect_same_pebbles(const dem::ParticleStore& a, const dem::ParticleStore& b) {
  for (auto member : {&dem::ParticleStore::x, &dem::ParticleStore::y, &dem::ParticleStore::z, &dem::ParticleStore::vx,
                      &dem::ParticleStore::vy, &dem::ParticleStore::vz, &dem::ParticleStore::wx, &dem::ParticleStore::wy,
                      &dem::ParticleStore::wz, &dem::ParticleStore::radius, &dem::ParticleStore::elastic_compliance,
                      &dem::ParticleStore::shear_compliance, &dem::ParticleStore::mass, &dem::ParticleStore::fx,
                      &dem::ParticleStore::fy, &dem::ParticleStore::fz, &dem::ParticleStore::tx, &dem::ParticleStore::ty,
                      &dem::ParticleStore::tz, &dem::ParticleStore::density, &dem::ParticleStore::youngs_modulus,
                      &dem::ParticleStore::poisson_ratio, &dem::ParticleStore::crush_energy}) {
    ASSERT_EQ((a.*member).size(), (b.*member).size());
    EXPECT_EQ(differing_bits(a.*member, b.*member), 0u);
  }
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.owner, b.owner);
}

// The numerical guards' last good state (scenario/compression.cpp): saved without the lists into
// a state that held a whole one before, it is the state make_list_free makes of save_state's, to
// every pebble array's bits, and a Simulation made from it goes on bit for bit.
TEST(StateRestore, AListFreeSaveIsMakeListFreeOfTheWholeStateAndContinuesBitForBit) {
  const ScopedThreads one(1);
  auto original = lattice_scene();
  for (int k = 0; k < 300; ++k) original.step();
  dem::SimulationState kept;
  original.save_state(kept);  // capacity and lists of an earlier, whole save
  for (int k = 0; k < 400; ++k) original.step();
  auto reference = dem::save_state(original);
  ASSERT_TRUE(dem::make_list_free(reference));
  original.save_list_free_state(kept);
  ASSERT_TRUE(dem::is_list_free(kept));
  ASSERT_GT(original.particles().extended_size(), original.particles().size()) << "no ghosts: the scene does not test it";

  const auto& a = reference.particles;
  const auto& b = kept.particles;
  ASSERT_EQ(b.extended_size(), b.size());
  expect_same_pebbles(a, b);
  EXPECT_TRUE(b.ghost_id.empty());
  const auto& h = *reference.pending_history;
  const auto& g = *kept.pending_history;
  EXPECT_GT(h.pair_other.size(), 5u) << "no springs to carry: the scene does not test it";
  EXPECT_EQ(h.pair_start, g.pair_start);
  EXPECT_EQ(h.pair_other, g.pair_other);
  EXPECT_EQ(differing_bits(h.pair_sx, g.pair_sx) + differing_bits(h.pair_sy, g.pair_sy) + differing_bits(h.pair_sz, g.pair_sz), 0u);
  EXPECT_EQ(h.wall_start, g.wall_start);
  EXPECT_EQ(h.wall_index, g.wall_index);
  EXPECT_EQ(differing_bits(reference.x0, kept.x0) + differing_bits(reference.y0, kept.y0) + differing_bits(reference.z0, kept.z0), 0u);
  EXPECT_EQ(kept.steps, reference.steps);
  EXPECT_EQ(kept.pairs.size(), 0u);
  EXPECT_EQ(kept.wall_contacts.size(), 0u);
  EXPECT_TRUE(kept.ghost_offsets.empty());
  EXPECT_TRUE(dem::validate_state(kept, 1000).empty()) << dem::validate_state(kept, 1000);

  for (int k = 0; k < 900; ++k) original.step();
  dem::Simulation restored(std::move(kept));
  for (int k = 0; k < 900; ++k) restored.step();
  const auto x = fingerprint(original, false), y = fingerprint(restored, false);
  ASSERT_EQ(x.size(), y.size());
  EXPECT_EQ(differing_bits(x, y), 0u) << differing_bits(x, y) << " of " << x.size() << " values differ after the restart";
}

// A serial run's guards keep their last good state with the pebbles' motion only (scenario/
// compression.cpp). Its constants, taken later from the bed by id, after re-sorts have moved the
// pebbles in memory, are those a whole save would have held, to every bit, and a Simulation
// made from it goes on bit for bit as one made from the whole save. None is made without them.
TEST(StateRestore, AMotionOnlySaveCompletedLaterFromTheBedIsTheWholeSave) {
  const ScopedThreads one(1);
  auto original = lattice_scene();
  for (int k = 0; k < 300; ++k) original.step();
  dem::SimulationState whole, motion;
  original.save_list_free_state(whole);
  original.save_state(motion);  // capacity of an earlier, whole save: the motion-only one gives it back
  original.save_list_free_state(motion, dem::ParticleStore::OwnedArrays::motion);
  EXPECT_TRUE(whole.particles.has_constants());
  EXPECT_FALSE(motion.particles.has_constants());
  EXPECT_EQ(motion.particles.mass.capacity() + motion.particles.crush_energy.capacity() + motion.particles.owner.capacity(), 0u);
  EXPECT_THROW(dem::Simulation{dem::SimulationState(motion)}, std::logic_error);
  const std::vector<std::uint32_t> order_then = original.particles().id;
  for (int k = 0; k < 400; ++k) original.step();
  ASSERT_NE(original.particles().id, order_then) << "no re-sort since the save: the scene does not test the lookup by id";

  motion.particles.complete_constants(original.particles());
  ASSERT_TRUE(motion.particles.has_constants());
  const auto& a = whole.particles;
  const auto& b = motion.particles;
  expect_same_pebbles(a, b);
  EXPECT_TRUE(dem::validate_state(motion, 1000).empty()) << dem::validate_state(motion, 1000);

  dem::Simulation from_whole(std::move(whole)), from_motion(std::move(motion));
  for (int k = 0; k < 300; ++k) from_whole.step(), from_motion.step();
  const auto x = fingerprint(from_whole, false), y = fingerprint(from_motion, false);
  ASSERT_EQ(x.size(), y.size());
  EXPECT_EQ(differing_bits(x, y), 0u) << differing_bits(x, y) << " of " << x.size() << " values differ";
}

// The state a checkpoint borrows (Simulation::lend_state) is save_state's; meanwhile the
// simulation is empty, and after it, also when the use throws (a full disk), it has its state
// back and goes on bit for bit as a simulation that never lent it.
TEST(StateRestore, ALentStateIsTheSavedOneAndComesBackWhole) {
  const ScopedThreads one(1);
  auto lender = lattice_scene(), other = lattice_scene();
  for (int k = 0; k < 300; ++k) lender.step(), other.step();
  const auto saved = dem::save_state(lender);
  ASSERT_GT(saved.pairs.size(), 0u);
  bool used = false;
  lender.lend_state([&](dem::SimulationState& s) {
    used = true;
    EXPECT_EQ(lender.particles().size(), 0u) << "a copy, not the simulation's own arrays";
    ASSERT_EQ(s.particles.extended_size(), saved.particles.extended_size());
    EXPECT_EQ(differing_bits(s.particles.x, saved.particles.x) + differing_bits(s.particles.vx, saved.particles.vx) +
                  differing_bits(s.particles.fx, saved.particles.fx) + differing_bits(s.particles.mass, saved.particles.mass),
              0u);
    EXPECT_EQ(s.particles.id, saved.particles.id);
    ASSERT_EQ(s.pairs.size(), saved.pairs.size());
    EXPECT_EQ(s.pairs.first, saved.pairs.first);
    EXPECT_EQ(differing_bits(s.pairs.shear_x, saved.pairs.shear_x) + differing_bits(s.x0, saved.x0), 0u);
    EXPECT_EQ(s.pending_history.has_value(), saved.pending_history.has_value());
    EXPECT_EQ(s.steps, saved.steps);
    EXPECT_EQ(s.time, saved.time);
    EXPECT_EQ(s.walls.size(), saved.walls.size());
    EXPECT_TRUE(dem::validate_state(s, 1000).empty()) << dem::validate_state(s, 1000);
  });
  EXPECT_TRUE(used);
  EXPECT_THROW(lender.lend_state([](dem::SimulationState&) { throw std::runtime_error("disk full"); }), std::runtime_error);
  ASSERT_EQ(lender.particles().size(), saved.particles.size());
  for (int k = 0; k < 600; ++k) lender.step(), other.step();
  const auto x = fingerprint(lender, false), y = fingerprint(other, false);
  ASSERT_EQ(x.size(), y.size());
  EXPECT_EQ(differing_bits(x, y), 0u) << differing_bits(x, y) << " of " << x.size() << " values differ";
}

TEST(StateRestore, ConstantsAreTakenOnlyFromABedThatHoldsEveryPebble) {
  auto sim = lattice_scene();
  for (int k = 0; k < 20; ++k) sim.step();
  dem::SimulationState motion;
  sim.save_list_free_state(motion, dem::ParticleStore::OwnedArrays::motion);
  dem::ParticleStore fewer;
  fewer.assign_owned(sim.particles());
  fewer.id.back() = 1u << 20;  // the last pebble is not there
  EXPECT_THROW(motion.particles.complete_constants(fewer), std::invalid_argument);
}

TEST(StateRestore, ValidationRejectsInconsistentStates) {
  auto sim = lattice_scene();
  for (int k = 0; k < 50; ++k) sim.step();
  const auto good = dem::save_state(sim);
  ASSERT_TRUE(dem::validate_state(good, 1000).empty());
  auto bad = good;
  bad.pairs.first[0] = 1u << 30;
  EXPECT_FALSE(dem::validate_state(bad, 1000).empty());
  bad = good;
  bad.particles.x[3] = std::nan("");
  EXPECT_FALSE(dem::validate_state(bad, 1000).empty());
  bad = good;
  bad.particles.id[1] = bad.particles.id[0];
  EXPECT_FALSE(dem::validate_state(bad, 1000).empty());
  bad = good;
  bad.pairs.gather_start[5] = 1u << 31;
  EXPECT_FALSE(dem::validate_state(bad, 1000).empty());
  bad = good;
  bad.x0.pop_back();
  EXPECT_FALSE(dem::validate_state(bad, 1000).empty());
  EXPECT_FALSE(dem::validate_state(good, 10).empty());  // ids above the limit
}

namespace {

// Mean distance between pebbles next to each other in memory: small in a spatial order.
double mean_memory_neighbour_distance(const dem::ParticleStore& s) {
  double sum = 0;
  for (std::size_t i = 1; i < s.size(); ++i)
    sum += std::hypot(s.x[i] - s.x[i - 1], s.y[i] - s.y[i - 1], s.z[i] - s.z[i - 1]);
  return sum / static_cast<double>(s.size() - 1);
}

// Every pebble's position and velocity by id.
std::vector<double> by_id(const dem::ParticleStore& s) {
  std::vector<double> out(6 * s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    double* o = &out[6 * s.id[i]];
    o[0] = s.x[i], o[1] = s.y[i], o[2] = s.z[i], o[3] = s.vx[i], o[4] = s.vy[i], o[5] = s.vz[i];
  }
  return out;
}

}  // namespace

// A gathered checkpoint comes back in id order, which for a packing's insertion ids is no spatial
// order: the restore sorts the pebbles in space at once (a resumed 1,000,000-pebble run ran at about
// half its speed until its next periodic sort), and the run goes on with the same bits by id.
TEST(StateRestore, ARestoreInNoSpatialOrderSortsAndKeepsTheBits) {
  const ScopedThreads one(1);
  auto original = lattice_scene();
  for (int k = 0; k < 700; ++k) original.step();
  auto saved = dem::save_state(original);
  ASSERT_TRUE(dem::make_list_free(saved));
  const std::size_t n = saved.particles.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  stats::RandomStream rng(11);
  for (std::size_t i = n - 1; i > 0; --i) std::swap(order[i], order[static_cast<std::size_t>(rng.uniform(0.0, 1.0) * static_cast<double>(i + 1)) % (i + 1)]);
  saved.particles.permute(order);
  for (std::vector<double>* ref : {&saved.x0, &saved.y0, &saved.z0}) dem::permute_values(*ref, order);
  const double shuffled = mean_memory_neighbour_distance(saved.particles);
  dem::Simulation restored(std::move(saved));
  const double sorted = mean_memory_neighbour_distance(restored.particles());
  std::printf("[ measured ] mean distance of memory neighbours: %.3g m shuffled, %.3g m after the restore\n", shuffled, sorted);
  EXPECT_LT(sorted, 0.5 * shuffled);
  for (int k = 0; k < 900; ++k) original.step(), restored.step();
  const auto a = by_id(original.particles()), b = by_id(restored.particles());
  const std::size_t differing = differing_bits(a, b);
  EXPECT_EQ(differing, 0u) << differing << " of " << a.size() << " values differ after the restart";
}

}  // namespace reliability_state_restore_test
}  // namespace
