#include "physics/materials.h"

namespace pebbledem::physics {

const std::vector<Material>& material_presets() {
  static const std::vector<Material> presets{
      {"li4sio4", "Li4SiO4", 90e9, 0.24, 2400.0},
      {"li2tio3", "Li2TiO3", 124e9, 0.24, 3430.0},
  };
  return presets;
}

std::optional<Material> find_material(std::string_view name) {
  for (const auto& m : material_presets())
    if (m.name == name) return m;
  return std::nullopt;
}

}  // namespace pebbledem::physics
