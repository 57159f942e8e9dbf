#include "io/pvtu_writer.h"

#include <bit>

#include <fmt/format.h>

#include "io/atomic_file.h"

namespace pebbledem::io {

void write_particles_pvtu(const std::filesystem::path& path, const std::vector<std::string>& pieces,
                          const std::vector<std::string>& extra_fields) {
  const char* order = std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
  std::string text = fmt::format(
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"{}\" header_type=\"UInt64\">\n"
      "  <PUnstructuredGrid GhostLevel=\"0\">\n    <PPointData Scalars=\"radius_m\" Vectors=\"velocity_m_s\">\n",
      order);
  const auto array = [&](const char* type, const std::string& name, int components) {
    text += fmt::format("      <PDataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n", type, name, components);
  };
  // The same arrays, in the same order, as write_particles_vtu.
  array("Float64", "radius_m", 1);
  array("UInt32", "id", 1);
  array("Float64", "velocity_m_s", 3);
  array("Float64", "angular_velocity_rad_s", 3);
  array("Float64", "force_N", 3);
  for (const auto& name : extra_fields) array("Float64", name, 1);
  text += "    </PPointData>\n    <PPoints>\n";
  text += "      <PDataArray type=\"Float64\" Name=\"position_m\" NumberOfComponents=\"3\"/>\n";
  text += "    </PPoints>\n";
  for (const auto& piece : pieces) text += fmt::format("    <Piece Source=\"{}\"/>\n", piece);
  text += "  </PUnstructuredGrid>\n</VTKFile>\n";
  write_file_atomically(path, text);
}

}  // namespace pebbledem::io
