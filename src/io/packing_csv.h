#pragma once
// The packing format: one pebble per row, `id,x_m,y_m,z_m,r_m,density_kg_m3,E_Pa,poisson_ratio,
// crush_energy_J,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s`. `pebbledem pack` writes it and
// `pebbledem run --packing` reads it; so can any hand-written scene (two spheres colliding, a pebble
// between platens), which is why only the position and radius columns are required. Numbers are
// written as the shortest text that reads back to the same double, so a write-read round trip is
// bit-exact.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "dem/particles.h"
#include "scenario/config.h"

namespace pebbledem::io {

inline constexpr std::size_t kMaxPackingRows = 50'000'000;  // the config's n_pebbles limit

// Per-pebble properties for files without the optional material columns.
struct PackingDefaults {
  double density_kg_m3 = 2400.0;
  double E_Pa = 90e9;
  double poisson_ratio = 0.24;
  double crush_energy_J = 0.0;
};
// The config's material: density and Poisson ratio of [material], modulus E of [modulus].
PackingDefaults packing_defaults(const scenario::RunConfig& config);

// A packing as read, in SI units, one entry per row in file order.
struct Packing {
  std::string source;
  std::vector<std::string> columns;  // canonical names of the columns the file had, e.g. "x_m"
  std::vector<std::uint32_t> id;     // from the id column, else the row index
  std::vector<double> x, y, z, radius;
  std::vector<double> density, youngs_modulus, poisson_ratio, crush_energy;
  std::vector<double> vx, vy, vz, wx, wy, wz;

  std::size_t size() const { return x.size(); }
  // Whether the file had this column (canonical SI name: "E_Pa", "vx_m_s", ...).
  bool has(std::string_view column) const;
};

// Writes the owned pebbles of `store` atomically (complete or absent).
void write_packing_csv(const std::filesystem::path& path, const dem::ParticleStore& store);
// The same file with the owned pebbles in `order` (store indices, each below store.size()): the
// final state by id straight from the engine's store, without a copy of it (a run's outputs).
void write_packing_csv(const std::filesystem::path& path, const dem::ParticleStore& store,
                       const std::vector<std::uint32_t>& order);

// Reads a packing. Required columns x, y, z and r (each as _m, _mm or _um); optional id, material
// (density_kg_m3 or _g_cm3, E_Pa ... _GPa, poisson_ratio, crush_energy_J / _mJ / _uJ) and velocity
// (v*_m_s or _mm_s, w*_rad_s) columns. Throws InputError "<file>:<line>: <what>" for a missing,
// unknown or repeated column, a non-numeric or non-finite cell, a ragged row, r <= 0 or another
// impossible property, a duplicate id, an empty file or more than kMaxPackingRows rows.
// `max_rows` lowers the row limit (tests).
Packing read_packing_csv(const std::filesystem::path& path, const PackingDefaults& defaults,
                         std::size_t max_rows = kMaxPackingRows);
// The same from text (tests, fuzzing).
Packing parse_packing_csv(std::string_view text, std::string source, const PackingDefaults& defaults,
                          std::size_t max_rows = kMaxPackingRows);

// Appends the pebbles to a store (before it has ghosts), keeping their ids and velocities.
void add_to_store(const Packing& packing, dem::ParticleStore& store);
// Rows [begin, end) only (a rank's block of the rows in a distributed start).
void add_to_store(const Packing& packing, dem::ParticleStore& store, std::size_t begin, std::size_t end);

}  // namespace pebbledem::io
