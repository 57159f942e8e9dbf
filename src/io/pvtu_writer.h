#pragma once
// The ParaView index of a snapshot written in pieces (one .vtu per MPI rank, io/vtu_writer.h): a
// .pvtu that declares the point data of write_particles_vtu and lists the pieces, so ParaView
// opens the whole bed as one dataset. A .pvd series (write_pvd) may list .pvtu files.
#include <filesystem>
#include <string>
#include <vector>

namespace pebbledem::io {

// Writes atomically. `pieces` are file names relative to the .pvtu's folder; `extra_fields` the
// names of the extra per-pebble fields the pieces carry (write_particles_vtu's extra_fields).
void write_particles_pvtu(const std::filesystem::path& path, const std::vector<std::string>& pieces,
                          const std::vector<std::string>& extra_fields);

}  // namespace pebbledem::io
