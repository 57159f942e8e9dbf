// Micro-benchmarks of the engine's hot loops on a realistic dense bed.
//
// The scene is the paper's bed A.1 as packed by `pebbledem bench` (8,000 pebbles, settled under
// gravity, the platen placed on top): set PEBBLEDEM_BENCH_PACKING to its packing.csv (for example
// results/bench-cache/pack-*/packing.csv). Without it, a stand-in: a periodic FCC crystal of the
// same pebbles (R = 0.25 mm, E = 90 GPa) with nearest neighbours at 2R and a 1 um jitter, so that
// about half of the Verlet candidates touch, as in the settled bed.
//
// Each benchmark takes the OpenMP thread count as its argument; items/s is contacts/s for the
// kernels and pebbles/s for the per-pebble loops.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "dem/contact_forces.h"
#include "dem/integrator.h"
#include "dem/neighbor_search.h"
#include "dem/network_stability.h"
#include "dem/pair_normal_force.h"
#include "dem/periodic_images.h"
#include "dem/simulation.h"
#include "io/packing_csv.h"
#include "scenario/compression.h"

#include "fcc_crystal.h"

using namespace pebbledem;

namespace {

dem::Simulation make_fcc_scene() { return bench::make_fcc_crystal(12); }  // 4 * 12^3 = 6,912 pebbles

dem::Simulation make_bed_scene(const char* path) {
  scenario::RunConfig config;
  const auto packing = io::read_packing_csv(path, io::packing_defaults(config));
  dem::ParticleStore store;
  io::add_to_store(packing, store);
  auto setup = scenario::make_compression(config, std::move(store));
  return std::move(setup.simulation);
}

// One scene for all benchmarks, a few steps in (lists built, history non-zero).
dem::Simulation& scene() {
  static std::unique_ptr<dem::Simulation> sim = [] {
    const char* path = std::getenv("PEBBLEDEM_BENCH_PACKING");
    auto s = std::make_unique<dem::Simulation>(path && *path ? make_bed_scene(path) : make_fcc_scene());
    for (int k = 0; k < 20; ++k) s->step();
    return s;
  }();
  return *sim;
}

void add_scene_counters(benchmark::State& state, const dem::Simulation& sim) {
  const auto& pairs = sim.pair_contacts();
  std::size_t touching = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) touching += dem::pair_touching(pairs, k);
  const double n = static_cast<double>(sim.particles().size());
  state.counters["pebbles"] = n;
  state.counters["pairs_per_pebble"] = static_cast<double>(pairs.size()) / n;
  state.counters["touching_per_pebble"] = static_cast<double>(touching) / n;
}

void BM_ContactKernel(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const dem::Simulation& sim = scene();
  dem::PairContacts pairs = sim.pair_contacts();
  const double dt = sim.settings().timestep_s;
  for (auto _ : state) {
    dem::compute_pair_forces(sim.particles(), sim.settings().forces, dt, pairs);
    benchmark::DoNotOptimize(pairs.force_x.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pairs.size()));
  add_scene_counters(state, sim);
}

// The kernel as the engine runs it: material terms mixed once per list build (PairConstants).
void BM_ContactKernelPrecomputed(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const dem::Simulation& sim = scene();
  dem::PairContacts pairs = sim.pair_contacts();
  dem::PairConstants constants;
  constants.compute(sim.particles(), pairs);
  const double dt = sim.settings().timestep_s;
  for (auto _ : state) {
    dem::compute_pair_forces(sim.particles(), sim.settings().forces, dt, pairs, constants);
    benchmark::DoNotOptimize(pairs.force_x.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pairs.size()));
  add_scene_counters(state, sim);
}

void BM_WallContacts(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const dem::Simulation& sim = scene();
  dem::WallContacts walls = sim.wall_contacts();
  std::vector<dem::WallLoad> loads;
  for (auto _ : state) {
    dem::compute_wall_forces(sim.particles(), sim.walls(), sim.settings().forces, sim.settings().timestep_s, walls, loads);
    benchmark::DoNotOptimize(walls.force_x.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(std::max<std::size_t>(1, walls.size())));
}

void BM_Gather(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const dem::Simulation& sim = scene();
  dem::ParticleStore store = sim.particles();
  for (auto _ : state) {
    dem::gather_forces(store, sim.pair_contacts(), sim.wall_contacts(), sim.settings().forces);
    benchmark::DoNotOptimize(store.fx.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(store.size()));
}

// One force evaluation as the engine runs it (kernels in tasks, walls, the ordered sums); the
// counters split it into contacts and sums.
void BM_EvaluateForces(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const dem::Simulation& sim = scene();
  dem::ParticleStore store = sim.particles();
  dem::PairContacts pairs = sim.pair_contacts();
  dem::WallContacts walls = sim.wall_contacts();
  dem::PairConstants constants;
  constants.compute(store, pairs);
  dem::ForcePhaseTimes t;
  for (auto _ : state) {
    dem::evaluate_forces(store, sim.domain(), nullptr, sim.walls(), sim.settings().forces, sim.settings().timestep_s, pairs,
                         constants, walls, 0.0, t);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(store.size()));
  const double n = static_cast<double>(state.iterations());
  state.counters["contacts_us"] = 1e6 * t.contacts_s / n;
  state.counters["sums_us"] = 1e6 * t.sums_s / n;
}

void BM_NeighborBuild(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const dem::Simulation& sim = scene();
  dem::ParticleStore store = sim.particles();
  store.clear_ghosts();
  const auto history = dem::take_history_snapshot(sim.particles(), sim.pair_contacts(), sim.wall_contacts());
  double cutoff = 0;
  for (std::size_t i = 0; i < store.size(); ++i) cutoff = std::max(cutoff, 2.0 * store.radius[i]);
  cutoff += sim.settings().skin_m;
  dem::NeighborSearch search;
  dem::PairContacts pairs;
  dem::WallContacts walls;
  for (auto _ : state) {
    // What a rebuild does, but the spatial sort (every 20th) and the snapshot (below).
    const auto offsets = dem::build_periodic_ghosts(store, sim.domain(), cutoff);
    search.build(store, sim.domain(), offsets, dem::listed_along_now(store, sim.domain()), sim.walls(), sim.settings().skin_m, false,
                 history, pairs, walls);
    benchmark::DoNotOptimize(pairs.first.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(store.size()));
  state.counters["pairs_per_pebble"] = static_cast<double>(pairs.size()) / static_cast<double>(store.size());
}

void BM_HistorySnapshot(benchmark::State& state) {
  const dem::Simulation& sim = scene();
  for (auto _ : state) {
    auto h = dem::take_history_snapshot(sim.particles(), sim.pair_contacts(), sim.wall_contacts());
    benchmark::DoNotOptimize(h.pair_other.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sim.particles().size()));
}

void BM_Integrator(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const dem::Simulation& sim = scene();
  dem::ParticleStore store = sim.particles();
  const std::size_t n = store.size();
  const std::vector<double> x0(store.x.begin(), store.x.begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<double> y0(store.y.begin(), store.y.begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<double> z0(store.z.begin(), store.z.begin() + static_cast<std::ptrdiff_t>(n));
  const double dt = sim.settings().timestep_s;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dem::kick_drift(store, dt, x0, y0, z0, 0.0));
    dem::kick(store, dt);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

void BM_Step(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  dem::Simulation sim = scene();
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sim.particles().size()));
  state.counters["rebuilds"] = static_cast<double>(sim.rebuild_count());
  add_scene_counters(state, sim);
}

// One check of the loaded network's stable step (two power iterations of 25 steps over the
// touching contacts), as a compression run does every 1,000 steps: items/s is pebbles/s.
void BM_NetworkStability(benchmark::State& state) {
  const dem::Simulation& sim = scene();
  dem::NetworkStabilityWorkspace workspace;  // as a compression run keeps it between checks
  for (auto _ : state)
    benchmark::DoNotOptimize(dem::estimate_network_stability(sim.particles(), sim.pair_contacts(), sim.wall_contacts(), sim.walls(),
                                                             sim.settings().forces, 25, nullptr, &workspace));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sim.particles().size()));
  add_scene_counters(state, sim);
  // What a compression run keeps between checks.
  state.counters["workspace_B_per_pebble"] = static_cast<double>(workspace.bytes()) / static_cast<double>(sim.particles().size());
}

}  // namespace

BENCHMARK(BM_ContactKernel)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_ContactKernelPrecomputed)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_WallContacts)->Arg(1)->UseRealTime();
BENCHMARK(BM_Gather)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_EvaluateForces)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_NeighborBuild)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_HistorySnapshot)->UseRealTime();
BENCHMARK(BM_Integrator)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_Step)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_NetworkStability)->UseRealTime();
BENCHMARK_MAIN();
