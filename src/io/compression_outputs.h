#pragma once
// Writes a compression run's results into its folder as they come: stress_strain.csv (streamed to
// a .partial file, renamed when the run completes), contacts_at_peak.csv, particles_NNNN.vtu
// snapshots with a particles.pvd index, the final particles.csv, stress_strain.png and
// summary.json. Every file is complete or absent. Snapshots, the contacts at peak and whatever the
// caller hands over (checkpoints) are written by a thread of their own, in the order they came
// (io/background_writer.h): the loop pays only for the copy of what they write.
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/background_writer.h"
#include "io/vtu_writer.h"
#include "scenario/compression.h"

namespace pebbledem::io {

class CompressionFiles : public scenario::CompressionObserver {
 public:
  explicit CompressionFiles(std::filesystem::path dir, bool write_vtu = true);
  // Resuming a run from a checkpoint: keeps the first `rows` rows of stress_strain.csv.partial
  // (cutting whatever the interrupted run wrote after its checkpoint) and appends from there;
  // the snapshot index is rebuilt from the snapshot times. InputError when the folder holds
  // fewer rows than the checkpoint counts.
  CompressionFiles(std::filesystem::path dir, bool write_vtu, std::size_t rows, const std::vector<double>& snapshot_times);
  ~CompressionFiles() override;

  void on_sample(const scenario::CompressionSample& sample) override;
  void on_peak(const dem::Simulation& sim, const scenario::CompressionSample& sample) override;
  void on_snapshot(const dem::Simulation& sim, std::size_t index) override;
  bool output_in_flight() const override { return !snapshot_in_flight_.expired() || !contacts_in_flight_.expired(); }

  // Completes the outputs: renames stress_strain.csv, writes particles.csv, the plot and summary.json.
  void finish(const dem::Simulation& sim, const scenario::CompressionResult& result, nlohmann::json summary);

  // Queues contacts_at_peak.csv (the serial run's from on_peak, a split run's gathered on rank 0).
  void write_contacts_at_peak(std::vector<analysis::ContactRecord> contacts, std::vector<std::string> wall_names);
  // Flushes stress_strain.csv.partial to the system and queues `job` (a checkpoint's write) behind
  // the snapshots already queued, after an fsync of those rows: the rows it counts reach the disk
  // before it does. Rethrows an earlier background write's error.
  void write_after_rows(std::function<void()> job);
  // The run's output thread: drain() waits for every write and rethrows the first error.
  BackgroundWriter& writer() { return writer_; }
  // Adds a snapshot written elsewhere (the .pvtu of a run split between MPI ranks) to particles.pvd.
  void record_snapshot(double time_s, const std::string& file);

  static std::string csv_header();
  static std::string csv_row(const scenario::CompressionSample& sample);

 private:
  std::filesystem::path dir_;
  bool write_vtu_;
  std::filesystem::path partial_path_;
  std::ofstream stress_strain_;
  std::vector<PvdEntry> snapshots_;
  bool finished_ = false;
  std::weak_ptr<const PebbleSnapshot> snapshot_in_flight_;  // the copy the writer has not yet freed
  std::weak_ptr<const std::vector<analysis::ContactRecord>> contacts_in_flight_;  // the same for the peak's contacts
  BackgroundWriter writer_;  // last: its jobs write into the members above's files; joined first
};

// Writes the touching contacts as contacts_at_peak.csv: i,j,wall,fn_N,ft_N,overlap_m,E_star_Pa,R_star_m.
void write_contacts_csv(const std::filesystem::path& path, const std::vector<analysis::ContactRecord>& contacts,
                        const std::vector<std::string>& wall_names);

// Per-pebble largest normal contact force (pebble-pebble and wall) [N], indexed like the store.
std::vector<double> max_contact_force_per_pebble(const dem::Simulation& sim);
void max_contact_force_per_pebble(const dem::Simulation& sim, std::vector<double>& fmax);

// What a snapshot of the owned pebbles writes (positions, motion, forces, the modulus and the
// largest contact force of each), copied into `snapshot`'s arrays for an output thread.
void fill_snapshot(const dem::Simulation& sim, PebbleSnapshot& snapshot);

}  // namespace pebbledem::io
