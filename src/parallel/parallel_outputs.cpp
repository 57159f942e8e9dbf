#include "parallel/parallel_outputs.h"

#include <fmt/format.h>

#include "io/pvtu_writer.h"
#include "io/vtu_writer.h"
#include "parallel/mpi_session.h"
#include "parallel/state_transfer.h"

namespace pebbledem::parallel {

ParallelCompressionFiles::ParallelCompressionFiles(std::filesystem::path dir, bool write_vtu, io::CompressionFiles* files)
    : dir_(std::move(dir)), write_vtu_(write_vtu), files_(files) {}

void ParallelCompressionFiles::on_sample(const scenario::CompressionSample& sample) {
  if (files_) files_->on_sample(sample);
}

void ParallelCompressionFiles::on_peak(const dem::Simulation& sim, const scenario::CompressionSample&) {
  const auto contacts = gather_contacts(analysis::touching_contacts(sim));
  if (files_) files_->write_contacts_at_peak(contacts);
}

void ParallelCompressionFiles::on_snapshot(const dem::Simulation& sim, std::size_t index) {
  if (!write_vtu_) return;
  // Before the bed is split (the first snapshot of a fresh run) every rank holds all of it: rank 0
  // writes it as the only piece.
  const bool split = sim.exchange() != nullptr;
  const int rank = world_rank(), ranks = split ? world_size() : 1;
  if (split || rank == 0) {
    const auto& s = sim.particles();
    const auto fmax = io::max_contact_force_per_pebble(sim);
    std::vector<double> E(s.youngs_modulus.begin(), s.youngs_modulus.end());
    io::write_particles_vtu(dir_ / fmt::format("particles_{:04d}_{:04d}.vtu", index, rank), s,
                            {{"youngs_modulus_Pa", E}, {"max_contact_force_N", fmax}});
  }
  // Rank 0 lists the pieces once every rank has written its own.
  barrier();
  if (files_) {
    std::vector<std::string> pieces;
    for (int r = 0; r < ranks; ++r) pieces.push_back(fmt::format("particles_{:04d}_{:04d}.vtu", index, r));
    const std::string name = fmt::format("particles_{:04d}.pvtu", index);
    io::write_particles_pvtu(dir_ / name, pieces, {"youngs_modulus_Pa", "max_contact_force_N"});
    files_->record_snapshot(sim.time(), name);
  }
}

}  // namespace pebbledem::parallel
