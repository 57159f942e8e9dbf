#pragma once
// The outputs of a compression run split between MPI ranks: the same files as a serial run, so a
// reader cannot tell how it ran. Rank 0 writes stress_strain.csv, summary.json and particles.csv
// through io::CompressionFiles (the samples are bed-wide on every rank already); contacts_at_peak.csv
// is gathered to rank 0; a snapshot is one .vtu piece per rank (its own pebbles) tied by a .pvtu
// that particles.pvd lists. Every rank calls every method (they are collective).
//
// Each rank's piece is written by an output thread (io/background_writer.h: rank 0's is its
// CompressionFiles' writer, every other rank has one of its own) from a copy taken at the
// snapshot's step, so the loop pays for the copy, not the encoding. particles.pvd lists a snapshot
// only once every rank's piece of it is on disk: its .pvtu is written when the ranks next meet
// for a snapshot, or at commit_snapshot() (before a checkpoint, which counts the snapshot, and at
// the end of the run). PEBBLEDEM_SYNC_OUTPUT=1 writes the pieces in the loop, with the same bytes.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>

#include "io/background_writer.h"
#include "io/compression_outputs.h"
#include "io/vtu_writer.h"
#include "scenario/compression.h"

namespace pebbledem::parallel {

class ParallelCompressionFiles : public scenario::CompressionObserver {
 public:
  // `files`: rank 0's writer; null on the other ranks.
  ParallelCompressionFiles(std::filesystem::path dir, bool write_vtu, io::CompressionFiles* files);

  void on_sample(const scenario::CompressionSample& sample) override;
  void on_peak(const dem::Simulation& sim, const scenario::CompressionSample& sample) override;
  void on_snapshot(const dem::Simulation& sim, std::size_t index) override;

  // Waits for this rank's pieces, then (rank 0) queues the last snapshot's .pvtu and its entry in
  // particles.pvd. Collective; rethrows a piece's write error.
  void commit_snapshot();

 private:
  io::BackgroundWriter& writer() { return files_ ? files_->writer() : *own_writer_; }
  // The snapshot whose pieces are written or being written, not yet in particles.pvd.
  struct Uncommitted {
    std::size_t index = 0;
    double time_s = 0.0;
    int pieces = 1;
  };
  void list_snapshot(const Uncommitted& snapshot);

  std::filesystem::path dir_;
  bool write_vtu_;
  io::CompressionFiles* files_;
  std::optional<Uncommitted> uncommitted_;
  io::RefilledBuffer<io::PebbleSnapshot> piece_;  // this rank's pebbles, refilled for each snapshot
  std::unique_ptr<io::BackgroundWriter> own_writer_;  // ranks other than 0, when they write snapshots
};

}  // namespace pebbledem::parallel
