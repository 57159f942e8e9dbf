#pragma once
// Unit suffixes of config keys and table columns. A quantity is named by its base name and a unit
// suffix (`radius_mm`, `max_stress_MPa`); every unit of the same dimension is accepted and converted
// to SI on reading, so users write values in the units of their lab sheets and the code sees SI only.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pebbledem::io {

enum class Dimension {
  none,  // dimensionless: the key has no suffix
  length,
  stress,  // also Young's modulus
  energy,
  time,
  velocity,
  density,
  acceleration,
  angular_velocity,
  velocity_per_stress,  // servo gain
};

// Every unit is a power of ten of its SI unit. Conversions multiply or divide by that exact power
// (never multiply by an inexact 1e-3), so 0.25 mm reads as the double nearest 0.00025 m, the same
// value as writing 0.00025 in m.
struct Unit {
  std::string_view suffix;  // as written after the base name and '_', e.g. "mm"
  int power_of_ten = 0;     // SI value = written value * 10^power_of_ten

  double to_si(double written) const;
  double from_si(double si) const;
};

// Units of a dimension, the SI unit first. Empty for Dimension::none.
const std::vector<Unit>& units_of(Dimension dimension);
// "a length", "a stress", ... for messages.
std::string_view dimension_name(Dimension dimension);
// The SI suffix of a dimension ("m", "Pa", ...); empty for Dimension::none.
std::string_view si_suffix(Dimension dimension);
// The unit with this suffix in this dimension, or nullopt.
std::optional<Unit> find_unit(Dimension dimension, std::string_view suffix);
// The dimension that owns this suffix in any dimension (for "radius is a length, not a stress").
std::optional<Dimension> dimension_of_suffix(std::string_view suffix);
// "radius_m, radius_mm or radius_um": the accepted spellings of a dimensioned base name.
std::string spellings(std::string_view base, Dimension dimension);

// Levenshtein distance, for did-you-mean suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);
// The candidate closest to `word`, if it is close enough to be a plausible typo.
std::optional<std::string> closest_match(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace pebbledem::io
