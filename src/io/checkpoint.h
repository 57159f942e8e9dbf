#pragma once
// Checkpoints of `pebbledem run` and `pebbledem pack` (checkpoint.bin in the results folder): a versioned binary file
// with everything needed to continue the run bit for bit: the simulation's full state
// (dem/simulation_state.h), the loading programme's state (scenario::CompressionState, which also
// counts the rows already in stress_strain.csv.partial and the snapshots written), the oedometer
// frame, the effective config and the summary's provenance.
//
// Layout: magic "PBDMCKPT", format version (u32), pebbledem version (string), FNV-1a hashes of the
// effective config and of the packing (u64 each), payload size and FNV-1a checksum (u64 each),
// then the payload. Written through AtomicFile (temporary file, fsync, rename, fsync of the
// folder), so a crash at any instant leaves the previous checkpoint intact. The reader refuses
// anything malformed, truncated, forged or from another version with a one-line InputError.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "analysis/bed_sample.h"
#include "dem/simulation_state.h"
#include "io/packing_csv.h"
#include "scenario/compression.h"
#include "scenario/config.h"
#include "scenario/packing.h"

namespace pebbledem::io {

inline constexpr std::uint32_t kCheckpointFormat = 8;  // 2: the time-step state of the contact-network check; 3: no tangential wall loads; 4: local damping, packing checkpoints; 5: the events the stress called for a step before; 6: no stored inverse mass and inertia; 7: no stored pair normal forces; 8: the seating candidate
inline constexpr const char* kCheckpointName = "checkpoint.bin";

struct Checkpoint {
  std::string pebbledem_version = PEBBLEDEM_VERSION;
  std::uint64_t config_hash = 0;
  std::uint64_t packing_hash = 0;
  // The effective config it ran with (TOML, SI), with what the hash leaves out (the checkpoint
  // interval, [parallel]), so that a resume without CONFIG keeps writing checkpoints as before.
  std::string config_text;
  std::string summary_json;   // provenance gathered before the compression began
  dem::SimulationState simulation;
  analysis::OedometerFrame frame;
  std::string timestep_description;
  scenario::CompressionState compression;
  // A checkpoint of `pebbledem pack` instead (frame, time-step description and compression unused).
  bool is_packing = false;
  scenario::PackingProgress packing;
};

// FNV-1a of the effective config without what cannot change the results (the file it came from,
// the wall-clock checkpoint interval).
std::string hashed_config_text(const scenario::RunConfig& config);
std::uint64_t config_hash(const scenario::RunConfig& config);
// FNV-1a of the packing a run started from: geometry, properties and velocities of every pebble.
std::uint64_t packing_hash(const dem::ParticleStore& particles);
// The same from the rows of a packing file, without making a store of them (equal to the hash of
// the store add_to_store makes from them).
std::uint64_t packing_hash(const Packing& packing);
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t seed = 14695981039346656037ull);

std::string encode_checkpoint(const Checkpoint& checkpoint);
// Parses and validates; `source` names the input in messages.
Checkpoint decode_checkpoint(std::string_view bytes, const std::string& source);

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
Checkpoint read_checkpoint(const std::filesystem::path& path);

// Refuses, with a one-line InputError, a checkpoint from another pebbledem version or config, or
// (when the packing is known) from another packing.
void check_checkpoint_matches(const Checkpoint& checkpoint, const scenario::RunConfig& config, const std::string& source);
void check_checkpoint_packing(const Checkpoint& checkpoint, std::uint64_t packing, const std::string& source);

}  // namespace pebbledem::io
