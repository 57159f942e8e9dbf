#pragma once
// Built-in material presets (SI units). Sources in docs/physics.md.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pebbledem::physics {

struct Material {
  std::string name;       // preset key, e.g. "li4sio4"
  std::string formula;    // e.g. "Li4SiO4"
  double E_bulk_Pa;       // Young's modulus of the highly sintered bulk (the kappa = 1 reference)
  double poisson_ratio;
  double density_kg_m3;
};

struct ElasticSolid {
  double E_Pa;
  double poisson_ratio;
};

// Li4SiO4: E_bulk 90 GPa (Van Lew et al. 2015, KIT practice), nu 0.24 (Toyama database ch. 7.2.2),
//          density 2400 kg/m3 (theoretical density, ICSD 21418).
// Li2TiO3: E_bulk 124 GPa (Van Lew et al. 2015), nu 0.24 (Gierszewski 1998 at 20 % porosity),
//          density 3430 kg/m3 (van der Laan & Muis 1999).
const std::vector<Material>& material_presets();
std::optional<Material> find_material(std::string_view name);

// Hardened tool steel anvil (E 210 GPa, nu 0.30): the default assumption for crush-test anvils.
inline constexpr ElasticSolid kHardenedSteelAnvil{210e9, 0.30};
// UCLA Zwick anvils of Van Lew's data: a nickel alloy, E 220 GPa, nu 0.27.
inline constexpr ElasticSolid kUclaNickelAlloyAnvil{220e9, 0.27};
// Steel walls of the paper's DEM beds: E 220 GPa; nu 0.30 (steel, not given in the paper).
inline constexpr ElasticSolid kPaperSteelWall{220e9, 0.30};

}  // namespace pebbledem::physics
