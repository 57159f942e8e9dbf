// Micro-benchmarks of the outputs a run writes while it steps: a ParaView snapshot of the bed
// (write_particles_vtu) and a checkpoint (state save, encode_checkpoint, the atomic write), whole,
// as the loop paid them before the output thread (and pays them with PEBBLEDEM_SYNC_OUTPUT=1), and
// the part the loop still pays with it (io/background_writer.h): the copy of what is written, into
// the last one's memory. docs/performance.md, "Output off the loop".
//
// The bed is the periodic FCC crystal of bench/fcc_crystal.h, 4 n^3 pebbles for the argument n, a
// few steps in (lists built, history non-zero). Files go to PEBBLEDEM_BENCH_OUT (a
// folder; default the system's temporary folder). items/s is pebbles/s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include "dem/simulation.h"
#include "dem/simulation_state.h"
#include "io/atomic_file.h"
#include "io/checkpoint.h"
#include "io/compression_outputs.h"
#include "io/vtu_writer.h"

#include "fcc_crystal.h"

using namespace pebbledem;

namespace {

std::filesystem::path out_dir() {
  const char* dir = std::getenv("PEBBLEDEM_BENCH_OUT");
  return dir && *dir ? std::filesystem::path(dir) : std::filesystem::temp_directory_path();
}

std::unique_ptr<dem::Simulation> make_crystal(int cells) {
  auto sim = std::make_unique<dem::Simulation>(bench::make_fcc_crystal(cells));
  for (int k = 0; k < 5; ++k) sim->step();  // lists built, history non-zero
  return sim;
}

// One crystal per size, built once.
dem::Simulation& crystal(int cells) {
  static std::map<int, std::unique_ptr<dem::Simulation>> scenes;
  auto& s = scenes[cells];
  if (!s) s = make_crystal(cells);
  return *s;
}

std::vector<io::NamedField> extra_fields(const dem::ParticleStore& s) {
  return {{"youngs_modulus_Pa", std::vector<double>(s.youngs_modulus.begin(), s.youngs_modulus.begin() + s.size())},
          {"max_contact_force_N", std::vector<double>(s.size(), 1.0)}};
}

// A whole snapshot, formatted and written (AtomicFile: fsync and rename included).
void BM_WriteVtu(benchmark::State& state) {
  const auto& s = crystal(static_cast<int>(state.range(0))).particles();
  const auto fields = extra_fields(s);
  const auto path = out_dir() / "bench_output.vtu";
  for (auto _ : state) io::write_particles_vtu(path, s, fields);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * s.size()));
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  std::filesystem::remove(path);
}

// What a snapshot handed to the writer thread leaves in the loop: io::fill_snapshot, the copy of
// the fields it writes (the largest contact force per pebble included) into the arrays of the
// last snapshot, as a split run's ranks call it.
void BM_SnapshotForWriter(benchmark::State& state) {
  const auto& sim = crystal(static_cast<int>(state.range(0)));
  io::PebbleSnapshot snapshot;
  io::fill_snapshot(sim, snapshot);  // the last snapshot's arrays, whose memory the loop refills
  for (auto _ : state) {
    io::fill_snapshot(sim, snapshot);
    benchmark::DoNotOptimize(snapshot.x.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * sim.particles().size()));
}

// The same into a fresh snapshot, page faults included, as CompressionFiles::on_snapshot does
// since session 24 (the writer frees it, off the clock here).
void BM_FreshSnapshotForWriter(benchmark::State& state) {
  const auto& sim = crystal(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto snapshot = std::make_unique<io::PebbleSnapshot>();
    io::fill_snapshot(sim, *snapshot);
    benchmark::DoNotOptimize(snapshot->x.data());
    state.PauseTiming();
    snapshot.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * sim.particles().size()));
}

// A whole checkpoint: state save, encoding and the atomic write.
void BM_WriteCheckpoint(benchmark::State& state) {
  auto& sim = crystal(static_cast<int>(state.range(0)));
  const auto path = out_dir() / "bench_output_checkpoint.bin";
  for (auto _ : state) {
    io::Checkpoint c;
    sim.save_state(c.simulation);
    io::write_checkpoint(path, c);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * sim.particles().size()));
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  std::filesystem::remove(path);
}

// What a checkpoint handed to the writer thread leaves in the loop: the state saved into a fresh
// checkpoint (a split run's, cli/parallel_run.cpp; a serial run's in session 24 only, which since
// session 25 writes its checkpoints in the loop from the lent state), page faults included; the
// writer frees it, off the clock here.
void BM_CheckpointForWriter(benchmark::State& state) {
  auto& sim = crystal(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto c = std::make_unique<io::Checkpoint>();
    sim.save_state(c->simulation);
    benchmark::DoNotOptimize(c->simulation.particles.x.data());
    state.PauseTiming();
    c.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * sim.particles().size()));
}

// The same into the last checkpoint's arrays, as `pebbledem pack` still does (cli/pack.cpp).
void BM_RefilledCheckpointForWriter(benchmark::State& state) {
  auto& sim = crystal(static_cast<int>(state.range(0)));
  io::Checkpoint c;
  sim.save_state(c.simulation);  // the last checkpoint's arrays, whose memory the loop refills
  for (auto _ : state) {
    sim.save_state(c.simulation);
    benchmark::DoNotOptimize(c.simulation.particles.x.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * sim.particles().size()));
}

}  // namespace

// 4 n^3 pebbles: n = 12 is 6,912 (the paper's bed is 8,000), n = 50 is 500,000 (its 1 x 64 strip is 512,000).
BENCHMARK(BM_WriteVtu)->Arg(12)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SnapshotForWriter)->Arg(12)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FreshSnapshotForWriter)->Arg(12)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WriteCheckpoint)->Arg(12)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CheckpointForWriter)->Arg(12)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RefilledCheckpointForWriter)->Arg(12)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
