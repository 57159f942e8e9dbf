#pragma once
// Drives a CompressionRun for `pebbledem run`: checkpoints every [output] checkpoint_interval_s
// of wall time (and every --checkpoint-every-steps steps), a checkpoint and a clean exit on
// SIGINT or SIGTERM, the last good state as a checkpoint when a numerical guard stops the run
// (replayed from the last checkpoint: a fresh run writes one of its start),
// and the outputs completed (and the checkpoint removed) when the programme finishes.
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "io/compression_outputs.h"
#include "scenario/compression.h"

namespace pebbledem::cli {

struct CheckpointedRunInputs {
  std::filesystem::path dir;
  const scenario::RunConfig* config = nullptr;
  scenario::CompressionSetup* setup = nullptr;
  io::CompressionFiles* files = nullptr;
  nlohmann::json summary;          // provenance, completed by the result at the end
  std::uint64_t packing_hash = 0;
  std::uint64_t checkpoint_every_steps = 0;  // 0: wall-clock interval only
  int threads = 1;
  scenario::ProgressReporter* progress = nullptr;
  bool resumed = false;  // from the checkpoint in `dir` (a fresh run writes one of its start)
};

// Returns the exit status: 0 (or 4 for a cycle that did not complete), 128 + signal when stopped
// by SIGINT/SIGTERM after writing a checkpoint. A SimulationError of a guard propagates after the
// last good state was written as the checkpoint.
int drive_checkpointed_run(scenario::CompressionRun& run, CheckpointedRunInputs& in);

}  // namespace pebbledem::cli
