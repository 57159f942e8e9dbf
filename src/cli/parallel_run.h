#pragma once
// `mpirun -np N pebbledem run CONFIG --out DIR` and `mpirun -np N pebbledem run --resume DIR`: the
// run of run.cpp split between N MPI ranks (docs/scaling.md). The same outputs as a serial run,
// with the same bits; snapshots in per-rank pieces tied by a .pvtu; checkpoints gathered on rank 0
// in a form any number of ranks (one included) resumes. run.cpp calls these when N > 1.
#include <cstdint>
#include <memory>
#include <string>

#include "cli/run_support.h"
#include "parallel/decomposition.h"
#include "parallel/halo_exchange.h"
#include "scenario/config.h"
#include "scenario/packing.h"

namespace pebbledem::cli {

// The grid a split run may take, from [parallel] grid_x/grid_y/grid_z and split_periodic.
parallel::GridRequest grid_request(const scenario::ParallelConfig& config);
// How the boundaries follow the run, from [parallel] balance and max_imbalance.
parallel::LoadBalance load_balance(const scenario::ParallelConfig& config);

// Splits `sim`, which every rank holds whole (the same state everywhere), between the calling
// thread's ranks: each keeps its own sub-domain (`scale`, `bench --ranks`, a study's split bed).
std::unique_ptr<parallel::HaloExchange> split_whole_bed(dem::Simulation& sim, const scenario::ParallelConfig& config);

// The summary.json key of the rank count ("thread_ranks" or "mpi_ranks") and the ranks' name in
// messages ("thread ranks" or "MPI ranks").
const char* ranks_summary_key();
const char* rank_kind();

// The packing split between the ranks mpirun started (all of them pack together; the bed comes
// back whole on rank 0). The compaction keeps the periodic y whole (it shrinks it): a config that
// asks for [parallel] grid_y > 1 there is refused.
scenario::PackSplit pack_split(const scenario::RunConfig& config);

int parallel_fresh_run(const CommonRunOptions& options, const std::string& packing_path, std::uint64_t checkpoint_every_steps);
int parallel_resumed_run(const CommonRunOptions& options, const std::string& packing_path, const std::string& resume_dir,
                         std::uint64_t checkpoint_every_steps);

}  // namespace pebbledem::cli
