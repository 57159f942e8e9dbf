#include "parallel/parallel_outputs.h"

#include <string>
#include <vector>

#include <fmt/format.h>

#include "io/pvtu_writer.h"
#include "parallel/mpi_session.h"
#include "parallel/state_transfer.h"

namespace pebbledem::parallel {

ParallelCompressionFiles::ParallelCompressionFiles(std::filesystem::path dir, bool write_vtu, io::CompressionFiles* files)
    : dir_(std::move(dir)), write_vtu_(write_vtu), files_(files) {
  if (write_vtu_ && !files_) own_writer_ = std::make_unique<io::BackgroundWriter>();
}

void ParallelCompressionFiles::on_sample(const scenario::CompressionSample& sample) {
  if (files_) files_->on_sample(sample);
}

void ParallelCompressionFiles::on_peak(const dem::Simulation& sim, const scenario::CompressionSample&) {
  const auto contacts = gather_contacts(analysis::touching_contacts(sim));
  if (files_) files_->write_contacts_at_peak(contacts, analysis::wall_names(sim));
}

void ParallelCompressionFiles::on_snapshot(const dem::Simulation& sim, std::size_t index) {
  if (!write_vtu_) return;
  // Before the bed is split (the first snapshot of a fresh run) every rank holds all of it: rank 0
  // writes it as the only piece.
  const bool split = sim.exchange() != nullptr;
  const int rank = world_rank(), pieces = split ? world_size() : 1;
  const auto path = dir_ / fmt::format("particles_{:04d}_{:04d}.vtu", index, rank);
  const Uncommitted snapshot{index, sim.time(), pieces};
  if (split || rank == 0) {
    // Into the buffer the last piece was written from: refill waits for that write if it is still
    // going, so once every rank is past the barrier below, every piece of the last snapshot is done.
    io::PebbleSnapshot& piece = piece_.refill(writer());
    io::fill_snapshot(sim, piece);
    writer().submit([path, buffer = piece_.share()] { io::write_particles_vtu(path, *buffer); });
  } else if (uncommitted_) {
    writer().drain();  // this rank wrote the last snapshot's piece but has none of this one
  }
  barrier();
  if (uncommitted_) list_snapshot(*uncommitted_);
  uncommitted_ = snapshot;
}

void ParallelCompressionFiles::commit_snapshot() {
  if (!uncommitted_) return;
  writer().drain();
  barrier();
  list_snapshot(*uncommitted_);
  uncommitted_.reset();
}

void ParallelCompressionFiles::list_snapshot(const Uncommitted& snapshot) {
  if (!files_) return;
  std::vector<std::string> pieces;
  for (int r = 0; r < snapshot.pieces; ++r) pieces.push_back(fmt::format("particles_{:04d}_{:04d}.vtu", snapshot.index, r));
  const std::string name = fmt::format("particles_{:04d}.pvtu", snapshot.index);
  // Behind this rank's pieces in the output thread's queue; particles.pvd is queued after it.
  files_->writer().submit([path = dir_ / name, pieces = std::move(pieces)] {
    io::write_particles_pvtu(path, pieces, {"youngs_modulus_Pa", "max_contact_force_N"});
  });
  files_->record_snapshot(snapshot.time_s, name);
}

}  // namespace pebbledem::parallel
