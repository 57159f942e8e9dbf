#pragma once
// The outputs of a compression run split between MPI ranks: the same files as a serial run, so a
// reader cannot tell how it ran. Rank 0 writes stress_strain.csv, summary.json and particles.csv
// through io::CompressionFiles (the samples are bed-wide on every rank already); contacts_at_peak.csv
// is gathered to rank 0; a snapshot is one .vtu piece per rank (its own pebbles) tied by a .pvtu
// that particles.pvd lists. Every rank calls every method (they are collective).
#include <filesystem>

#include "io/compression_outputs.h"
#include "scenario/compression.h"

namespace pebbledem::parallel {

class ParallelCompressionFiles : public scenario::CompressionObserver {
 public:
  // `files`: rank 0's writer; null on the other ranks.
  ParallelCompressionFiles(std::filesystem::path dir, bool write_vtu, io::CompressionFiles* files);

  void on_sample(const scenario::CompressionSample& sample) override;
  void on_peak(const dem::Simulation& sim, const scenario::CompressionSample& sample) override;
  void on_snapshot(const dem::Simulation& sim, std::size_t index) override;

 private:
  std::filesystem::path dir_;
  bool write_vtu_;
  io::CompressionFiles* files_;
};

}  // namespace pebbledem::parallel
