#pragma once
// ParaView snapshots of a bed: a VTK XML UnstructuredGrid (.vtu) with one vertex cell per owned
// pebble (ghost images are left out, so each pebble appears once), and a .pvd collection that
// strings snapshots into a time series. Arrays are inline base64 binary by default (compact, exact
// doubles, no appended raw section that breaks XML tools) or ASCII for reading by eye.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/particles.h"

namespace pebbledem::io {

// A per-pebble scalar written as point data (kappa, max_contact_force_N, ...): one value per owned
// pebble, in store order. The name says the unit, as every other column of the project does.
struct NamedField {
  std::string name;
  std::vector<double> values;
};

enum class VtuEncoding { binary, ascii };

// Writes the owned pebbles atomically. Point data: radius_m, id, velocity_m_s,
// angular_velocity_rad_s, force_N, then the extra fields. Throws std::invalid_argument for a field
// of the wrong length or a name that is empty, repeated or not [A-Za-z0-9_.+-], std::runtime_error
// if the file cannot be written.
void write_particles_vtu(const std::filesystem::path& path, const dem::ParticleStore& store,
                         const std::vector<NamedField>& extra_fields = {},
                         VtuEncoding encoding = VtuEncoding::binary);

// What a snapshot writes, copied out of a store (owned pebbles only): the fields of the file
// above, so that another thread can write it while the store moves on (io/background_writer.h).
// 108 bytes a pebble and the extra fields', against the whole store's several hundred.
struct PebbleSnapshot {
  std::vector<double> x, y, z, radius, vx, vy, vz, wx, wy, wz, fx, fy, fz;
  std::vector<std::uint32_t> id;
  std::vector<NamedField> extra_fields;  // set by the caller, one value a pebble each
  // Copies the store's owned pebbles into these arrays, reusing their memory (a snapshot taken
  // into the last one's arrays costs the loop no page faults).
  void copy_from(const dem::ParticleStore& store);
  std::size_t size() const { return x.size(); }
};

// The same file as write_particles_vtu of the store the snapshot was taken from, byte for byte.
void write_particles_vtu(const std::filesystem::path& path, const PebbleSnapshot& snapshot,
                         VtuEncoding encoding = VtuEncoding::binary);

// One snapshot of a time series; `file` is relative to the .pvd's folder.
struct PvdEntry {
  double time_s = 0.0;
  std::string file;
};

// Writes a ParaView collection atomically. Throws std::invalid_argument for a non-finite time.
void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries);

}  // namespace pebbledem::io
