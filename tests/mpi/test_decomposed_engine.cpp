// The decomposed engine against the serial one, under mpirun -np 2 and on 2 thread ranks
// (docs/validation.md, cases M1-M3 and M10):
// the same stirred bed stepped serially (every rank holds a full serial copy) and split between the
// ranks, side by side. Tolerance: none. Every pebble's position, velocity, spin, force and torque,
// every wall load at every step, every bed measurement and every touching contact must have the
// same bits. A decomposition that lost a pair at a sub-domain face, counted one twice, summed a
// pebble's forces in another order, computed a periodic pair in another frame, dropped a spring
// when a pebble migrated, or reduced a sum in another order, would differ in the last bits at once
// (and, the bed being chaotic, by orders of magnitude within the 1,000 steps).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <map>
#include <string>
#include <tuple>

#include "analysis/bed_sample.h"
#include "decomposed_bed.h"
#include "dem/network_stability.h"
#include "dem/simulation_state.h"
#include "parallel/halo_exchange.h"
#include "parallel/state_transfer.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace mpi_decomposed_engine_test {

using namespace pebbledem;

namespace {

int rank() { return parallel::world().rank(); }

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

int ranks() { return parallel::world().size(); }

using mpitest::split;

// Pebbles of `whole` (a gathered state, on rank 0) against `serial`, by id: how many differ in any bit.
std::size_t differing_pebbles(const dem::ParticleStore& whole, const dem::ParticleStore& serial) {
  std::map<std::uint32_t, std::size_t> at;
  for (std::size_t i = 0; i < serial.size(); ++i) at[serial.id[i]] = i;
  std::size_t differ = whole.size() == serial.size() ? 0 : 1;
  for (std::size_t k = 0; k < whole.size(); ++k) {
    const auto found = at.find(whole.id[k]);
    if (found == at.end()) {
      ++differ;
      continue;
    }
    const std::size_t i = found->second;
    bool ok = true;
    using Field = std::vector<double> dem::ParticleStore::*;
    for (const Field v : std::initializer_list<Field>{&dem::ParticleStore::x, &dem::ParticleStore::y, &dem::ParticleStore::z, &dem::ParticleStore::vx,
                          &dem::ParticleStore::vy, &dem::ParticleStore::vz, &dem::ParticleStore::wx, &dem::ParticleStore::wy,
                          &dem::ParticleStore::wz, &dem::ParticleStore::fx, &dem::ParticleStore::fy, &dem::ParticleStore::fz,
                          &dem::ParticleStore::tx, &dem::ParticleStore::ty, &dem::ParticleStore::tz})
      ok = ok && same((whole.*v)[k], (serial.*v)[i]);
    if (!ok) ++differ;
  }
  return differ;
}

// The wall loads of two runs, normal and tangential (the tangential sums are collective in a split
// run: every rank calls this at once).
bool same_loads(const dem::Simulation& sa, const dem::Simulation& sb) {
  const auto &a = sa.wall_loads(), &b = sb.wall_loads();
  const auto shear_a = sa.wall_shear_loads(), shear_b = sb.wall_shear_loads();
  if (a.size() != b.size()) return false;
  for (std::size_t w = 0; w < a.size(); ++w)
    if (!same(a[w].normal, b[w].normal) || !same(shear_a[w].x, shear_b[w].x) || !same(shear_a[w].y, shear_b[w].y) ||
        !same(shear_a[w].z, shear_b[w].z) || a[w].contacts != b[w].contacts)
      return false;
  return true;
}

bool same_sample(const analysis::BedSample& a, const analysis::BedSample& b) {
  bool ok = a.contacts == b.contacts;
  for (std::size_t c = 0; c < 6; ++c) ok = ok && same(a.stress_Pa[c], b.stress_Pa[c]);
  for (auto m : {&analysis::BedSample::platen_stress_Pa, &analysis::BedSample::bottom_stress_Pa,
                 &analysis::BedSample::side_wall_stress_Pa, &analysis::BedSample::packing_fraction,
                 &analysis::BedSample::coordination_number, &analysis::BedSample::mean_contact_force_N,
                 &analysis::BedSample::max_contact_force_N, &analysis::BedSample::kinetic_energy_J})
    ok = ok && same(a.*m, b.*m);
  return ok;
}

// Pairs of this rank's list between a halo copy (the lower id, raw) and a periodic image of an
// owned pebble: pairs across both a periodic face and the sub-domain face, computed in the frame
// of the other rank's pebble, summed over ranks.
long long halo_first_pairs(const dem::Simulation& sim) {
  long long count = 0;
  const auto& s = sim.particles();
  const auto& pairs = sim.pair_contacts();
  for (std::size_t k = 0; k < pairs.size(); ++k)
    count += pairs.first[k] >= s.size() && pairs.second[k] >= s.size() && s.owner[pairs.second[k]] != pairs.second[k];
  return static_cast<long long>(mpitest::sum_over_ranks(static_cast<std::uint64_t>(count)));
}

struct Comparison {
  std::size_t steps_with_other_loads = 0;
  long long halo_first_pairs_seen = 0;
};

// Steps both and compares the wall loads (every rank has both) at every step.
// With `split_end` next_drifted the split run looks ahead at every step but the last: its steps
// then end in one meeting of the ranks that also refreshes the next step's halo
// (SubdomainExchange::sum_max_and_refresh), where plain steps refresh at their start.
Comparison step_both(dem::Simulation& serial, dem::Simulation& split_sim, int steps,
                     dem::Simulation::StepEnd split_end = dem::Simulation::StepEnd::settled) {
  Comparison c;
  for (int k = 0; k < steps; ++k) {
    const auto rebuilds = split_sim.rebuild_count();
    serial.step();
    split_sim.step(k + 1 < steps ? split_end : dem::Simulation::StepEnd::settled);
    if (!same_loads(serial, split_sim)) ++c.steps_with_other_loads;
    if (split_sim.rebuild_count() != rebuilds) c.halo_first_pairs_seen = std::max(c.halo_first_pairs_seen, halo_first_pairs(split_sim));
  }
  return c;
}

void expect_same_bed(const dem::Simulation& serial, const dem::Simulation& split_sim, const analysis::OedometerFrame& frame) {
  dem::SimulationState local;
  split_sim.save_state(local);
  const dem::SimulationState whole = parallel::gather_state(local);
  const auto serial_sample = analysis::sample_bed(serial, frame);
  const auto split_sample = analysis::sample_bed(split_sim, frame);  // collective
  const auto serial_contacts = analysis::touching_contacts(serial);
  const auto split_contacts = parallel::gather_contacts(analysis::touching_contacts(split_sim));
  EXPECT_TRUE(same_sample(serial_sample, split_sample)) << "bed measurements differ";
  if (rank() != 0) return;
  EXPECT_EQ(whole.particles.size(), serial.particles().size());
  EXPECT_EQ(differing_pebbles(whole.particles, serial.particles()), 0u) << "pebbles differ from the serial run";
  ASSERT_EQ(split_contacts.size(), serial_contacts.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < serial_contacts.size(); ++k) {
    const auto& a = serial_contacts[k];
    const auto& b = split_contacts[k];
    differ += !(a.i == b.i && a.j == b.j && a.wall == b.wall && same(a.normal_force_N, b.normal_force_N) &&
                same(a.tangential_force_N, b.tangential_force_N) && same(a.overlap_m, b.overlap_m));
  }
  EXPECT_EQ(differ, 0u) << "touching contacts differ";
}

}  // namespace

RANKS_TEST(DecomposedRun, TwoRanksGiveTheSerialBitsOver1000Steps) {
  auto serial = mpitest::stirred_bed(4.0);
  auto decomposed = mpitest::stirred_bed(4.0);
  const auto exchange = split(decomposed.simulation, 1.1);
  const dem::ParticleStore start = serial.simulation.particles();
  const auto c = step_both(serial.simulation, decomposed.simulation, 1000);
  EXPECT_EQ(c.steps_with_other_loads, 0u) << "wall loads differ from the serial run";
  expect_same_bed(serial.simulation, decomposed.simulation, serial.frame);
  // The time step the loaded network allows (it sets the step of a loading programme): a power
  // iteration over the contacts, split between the ranks with a halo exchange per iteration.
  const auto network = [](const dem::Simulation& sim) {
    return dem::estimate_network_stability(sim.particles(), sim.pair_contacts(), sim.wall_contacts(), sim.walls(),
                                           sim.settings().forces, 25, sim.exchange());
  };
  const auto serial_network = network(serial.simulation), split_network = network(decomposed.simulation);
  EXPECT_TRUE(same(serial_network.critical_timestep_s, split_network.critical_timestep_s))
      << serial_network.critical_timestep_s << " vs " << split_network.critical_timestep_s;
  EXPECT_EQ(serial_network.touching_contacts, split_network.touching_contacts);

  // The scene exercises what it claims to: migrations, halo copies, rebuilds, periodic wraps,
  // and periodic pairs across the sub-domain face.
  unsigned long long migrated = exchange->statistics().migrated_pebbles;
  migrated = mpitest::sum_over_ranks(migrated);
  const auto& s = serial.simulation.particles();
  std::map<std::uint32_t, double> y0;
  for (std::size_t i = 0; i < start.size(); ++i) y0[start.id[i]] = start.y[i];
  std::size_t wrapped = 0;
  for (std::size_t i = 0; i < s.size(); ++i) wrapped += std::fabs(s.y[i] - y0[s.id[i]]) > 0.5 * serial.simulation.domain().length(1);
  if (rank() == 0)
    std::printf("[ measured ] 1000 steps, %llu rebuilds, %s, %llu pebbles migrated, %llu halo copies on rank 0, %zu periodic "
                "wraps, up to %lld periodic pairs across the sub-domain face: all bits equal\n",
                static_cast<unsigned long long>(decomposed.simulation.rebuild_count()), exchange->decomposition().describe().c_str(),
                migrated, static_cast<unsigned long long>(exchange->statistics().halo_copies), wrapped, c.halo_first_pairs_seen);
  EXPECT_GT(migrated, 0u);
  EXPECT_GT(exchange->statistics().halo_copies, 0u);
  EXPECT_GT(decomposed.simulation.rebuild_count(), 5u);
  EXPECT_GT(wrapped, 0u);
  EXPECT_GT(c.halo_first_pairs_seen, 0);
}

// What a rank's crush check of its own pebbles reads (scenario/compression.cpp): every touching
// contact of every pebble it owns, with the serial run's bits, those with another rank's pebble
// included (touching_contacts counts such a pair on one rank only, so a check fed by it would miss
// the contact on the other).
RANKS_TEST(DecomposedRun, EveryRankSeesEveryContactOfItsOwnPebbles) {
  auto serial = mpitest::stirred_bed(4.0);
  auto decomposed = mpitest::stirred_bed(4.0);
  const auto exchange = split(decomposed.simulation, 1.1);
  step_both(serial.simulation, decomposed.simulation, 300);
  const auto key = [](const analysis::ContactRecord& c) { return std::make_tuple(c.i, c.j, c.wall); };
  std::map<std::tuple<std::uint32_t, std::int64_t, std::uint32_t>, const analysis::ContactRecord*> reference;
  const auto serial_contacts = analysis::touching_contacts(serial.simulation);
  for (const auto& c : serial_contacts) reference[key(c)] = &c;
  const auto& s = decomposed.simulation.particles();
  std::map<std::uint32_t, bool> owned;
  for (std::size_t i = 0; i < s.size(); ++i) owned[s.id[i]] = true;
  const auto mine = analysis::contacts_of_owned_pebbles(decomposed.simulation);
  // Serial contacts of owned pebbles: each must be among `mine`, with the same bits.
  std::size_t expected = 0, missing = 0, differ = 0;
  std::map<std::tuple<std::uint32_t, std::int64_t, std::uint32_t>, const analysis::ContactRecord*> seen;
  for (const auto& c : mine) seen[key(c)] = &c;
  for (const auto& [k, c] : reference) {
    if (!owned.count(c->i) && !(c->j >= 0 && owned.count(static_cast<std::uint32_t>(c->j)))) continue;
    ++expected;
    const auto found = seen.find(k);
    if (found == seen.end()) {
      ++missing;
      continue;
    }
    differ += !(same(found->second->normal_force_N, c->normal_force_N) && same(found->second->E_star_Pa, c->E_star_Pa) &&
                same(found->second->R_star_m, c->R_star_m));
  }
  // Contacts this rank sees but does not count: those with a pebble of the other rank.
  const std::size_t counted_here = analysis::touching_contacts(decomposed.simulation).size();
  unsigned long long across = mine.size() - counted_here;
  across = mpitest::sum_over_ranks(across);
  std::printf("[ measured ] rank %d: %zu contacts of its pebbles, %zu of them counted on the other rank; missing %zu, "
              "differing %zu\n", rank(), mine.size(), mine.size() - counted_here, missing, differ);
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(seen.size(), mine.size()) << "a contact listed twice";
  EXPECT_LE(mine.size(), expected) << "contacts of pebbles this rank does not own";
  EXPECT_GT(across, 0u) << "the scene has no contact across the sub-domain face";
}

RANKS_TEST(DecomposedRun, RebalancingAtEveryRebuildKeepsTheSerialBits) {
  // max_imbalance 1: the boundary moves to the median at every rebuild where the counts differ, so
  // pebbles migrate by the dozen, with their springs, far more often than in a real run.
  auto serial = mpitest::stirred_bed(3.0);
  auto decomposed = mpitest::stirred_bed(3.0);
  const auto exchange = split(decomposed.simulation, 1.0);
  const auto c = step_both(serial.simulation, decomposed.simulation, 600);
  EXPECT_EQ(c.steps_with_other_loads, 0u);
  expect_same_bed(serial.simulation, decomposed.simulation, serial.frame);
  unsigned long long migrated = exchange->statistics().migrated_pebbles;
  migrated = mpitest::sum_over_ranks(migrated);
  if (rank() == 0)
    std::printf("[ measured ] %llu rebalances, %llu pebbles migrated in 600 steps: all bits equal\n",
                static_cast<unsigned long long>(exchange->statistics().rebalances), migrated);
  EXPECT_GT(exchange->statistics().rebalances, 2u);
}

RANKS_TEST(DecomposedRun, GatheredStateResumesSeriallyBitForBit) {
  // Checkpoint and restart on another rank count: 400 steps on 2 ranks, the state gathered on
  // rank 0 (no lists: the restore rebuilds them without moving anything), 400 more serially there.
  auto serial = mpitest::stirred_bed(4.0);
  auto decomposed = mpitest::stirred_bed(4.0);
  const auto exchange = split(decomposed.simulation, 1.1);
  step_both(serial.simulation, decomposed.simulation, 400);
  dem::SimulationState local;
  decomposed.simulation.save_state(local);
  dem::SimulationState whole = parallel::gather_state(local);
  for (int k = 0; k < 400; ++k) serial.simulation.step();
  if (rank() != 0) return;
  ASSERT_TRUE(dem::is_list_free(whole));
  EXPECT_EQ(dem::validate_state(whole, 1u << 20), "");
  dem::Simulation resumed(std::move(whole));
  for (int k = 0; k < 400; ++k) resumed.step();
  EXPECT_EQ(differing_pebbles(resumed.particles(), serial.simulation.particles()), 0u);
  EXPECT_TRUE(same_loads(resumed, serial.simulation));
  EXPECT_EQ(resumed.rebuild_count(), serial.simulation.rebuild_count());
}


// The periodic y axis split (docs/validation.md, case M7): on 2 ranks the two halves of y, which
// are neighbours on both sides (across the cut and across the wrap); on 3 ranks (CTest entry
// mpi3.*) three slabs of 0.67 mm, each with two different neighbours; on 4 ranks (mpi4.*) 2 x 2 in
// x and y, corners across the wrap included. The halves are 1 mm wide against a
// halo of 0.51 mm, so many pebbles are within a halo of both faces (sent once on 2 ranks). The
// bed drifts along y at 4 m/s: pebbles wrap and migrate across the periodic face. Tolerance: none,
// as above. A copy shifted across the wrap instead of raw (pairs in the other frame), a pebble
// sent twice to the same neighbour (caught: this fails when the de-duplication is removed) or an
// image not made would change bits at once. The halves are too narrow to leave an empty gap, so
// the cell grid's fold does not happen here: tests/dem/test_neighbor_search.cpp checks it. The
// split run looks ahead (Simulation::StepEnd::next_drifted) against a serial run that does not, so
// each step's end is one meeting of the ranks that also refreshes the next step's halo, along
// both split axes on 4 ranks (the second axis after the first): a refresh skipped, sent before
// the drift or along the axes out of order would change bits.
RANKS_TEST(DecomposedRun, SplittingThePeriodicAxisGivesTheSerialBits) {
  auto serial = mpitest::stirred_bed(4.0);
  auto decomposed = mpitest::stirred_bed(4.0);
  parallel::GridRequest request;
  request.grid = ranks() == 4 ? std::array<int, 3>{2, 2, 1} : std::array<int, 3>{1, ranks(), 1};
  const auto exchange = split(decomposed.simulation, 1.1, request);
  ASSERT_EQ(exchange->decomposition().grid, request.grid);
  const auto c = step_both(serial.simulation, decomposed.simulation, 1000, dem::Simulation::StepEnd::next_drifted);
  EXPECT_EQ(c.steps_with_other_loads, 0u) << "wall loads differ from the serial run";
  expect_same_bed(serial.simulation, decomposed.simulation, serial.frame);
  unsigned long long migrated = exchange->statistics().migrated_pebbles;
  migrated = mpitest::sum_over_ranks(migrated);
  if (rank() == 0)
    std::printf("[ measured ] %d ranks, %s: 1000 steps, %llu rebuilds, %llu pebbles migrated, %llu halo copies on rank 0, up "
                "to %lld pairs of a halo copy with an image of an owned pebble: all bits equal\n",
                ranks(), exchange->decomposition().describe().c_str(),
                static_cast<unsigned long long>(decomposed.simulation.rebuild_count()), migrated,
                static_cast<unsigned long long>(exchange->statistics().halo_copies), c.halo_first_pairs_seen);
  EXPECT_GT(migrated, 0u);
  EXPECT_GT(c.halo_first_pairs_seen, 0) << "no pair across the wrap in the frame of the other rank's pebble";
  // Every step but the last looked ahead and ended in the one meeting.
  EXPECT_EQ(exchange->statistics().step_ends, 999u);
}

// The time balance (docs/validation.md, case M11): a rank that reports twice the work of the
// others for the same number of pebbles gets fewer pebbles at the next rebuild, as many as make
// the predicted times equal. Along a split into R slabs, rank 0 (the lowest slab) held n0 pebbles
// at 2 s, the others theirs at 1 s: the R + 1 seconds shared equally leave rank 0 a slab of
// (R + 1) / R seconds, n0 (R + 1) / (2 R) of its pebbles (3/4 of them on 2 ranks, 2/3 on 3).
// Tolerance: 3 pebbles (the histogram's bins and the pebbles' spacing at the cut). Ignoring the
// work (count weights) would leave n0, inverting it would give rank 0 more. The same report with
// [parallel] balance = "count" moves nothing: the counts are balanced.
RANKS_TEST(DecomposedRun, TimeBalanceGivesTheSlowerRankFewerPebbles) {
  auto bed = mpitest::stirred_bed(0.0);
  const auto outcome = [&](parallel::LoadBalance::By by) {
    dem::ParticleStore store = bed.simulation.particles();
    store.clear_ghosts();
    double max_radius = 0;
    for (double r : store.radius) max_radius = std::max(max_radius, r);
    parallel::HaloExchange exchange(store, bed.simulation.domain(), 2 * max_radius + bed.simulation.settings().skin_m,
                                    parallel::LoadBalance{by, 1.05});
    dem::HistorySnapshot history;
    history.pair_start.assign(store.size() + 1, 0), history.wall_start.assign(store.size() + 1, 0);
    exchange.migrate(store, history, nullptr, true, 0.0);  // every rank keeps its own sub-domain's pebbles
    const std::size_t before = store.size();
    exchange.migrate(store, history, nullptr, false, rank() == 0 ? 2.0 : 1.0);
    int split_axes = 0;
    for (int g : exchange.decomposition().grid) split_axes += g > 1;
    return std::tuple{before, store.size(), exchange.statistics().rebalances, split_axes};
  };
  const auto [before, after, rebalances, split_axes] = outcome(parallel::LoadBalance::By::time);
  if (rank() == 0)
    std::printf("[ measured ] %d ranks: rank 0 held %zu pebbles, %zu after the time balance (%d split axes)\n", ranks(), before, after,
                split_axes);
  EXPECT_EQ(rebalances, 1u);
  if (rank() == 0) {
    if (split_axes == 1) {
      const double expected = static_cast<double>(before) * (ranks() + 1) / (2.0 * ranks());
      EXPECT_NEAR(static_cast<double>(after), expected, 3.0);
    } else {
      EXPECT_LT(static_cast<double>(after), 0.95 * static_cast<double>(before));
    }
  }
  const auto [count_before, count_after, count_rebalances, count_axes] = outcome(parallel::LoadBalance::By::count);
  EXPECT_EQ(count_rebalances, 0u);
  EXPECT_EQ(count_after, count_before);
}

// The time balance at every rebuild (max_imbalance 1: any difference in the ranks' work moves the
// boundaries, wherever the clock puts them) keeps the serial bits, as M2 does for counts.
RANKS_TEST(DecomposedRun, TimeBalanceAtEveryRebuildKeepsTheSerialBits) {
  auto serial = mpitest::stirred_bed(3.0);
  auto decomposed = mpitest::stirred_bed(3.0);
  const auto exchange = split(decomposed.simulation, 1.0, {}, parallel::LoadBalance::By::time);
  const auto c = step_both(serial.simulation, decomposed.simulation, 600);
  EXPECT_EQ(c.steps_with_other_loads, 0u);
  expect_same_bed(serial.simulation, decomposed.simulation, serial.frame);
  if (rank() == 0)
    std::printf("[ measured ] %llu time rebalances in 600 steps: all bits equal\n",
                static_cast<unsigned long long>(exchange->statistics().rebalances));
  EXPECT_GE(exchange->statistics().rebalances, 1u);
}

}  // namespace mpi_decomposed_engine_test
}  // namespace
