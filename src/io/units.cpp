#include "io/units.h"

#include <algorithm>
#include <array>

namespace pebbledem::io {

namespace {
double exact_power_of_ten(int n) {
  double p = 1.0;
  for (int i = 0; i < n; ++i) p *= 10.0;  // exact up to 10^22
  return p;
}
}  // namespace

double Unit::to_si(double written) const {
  return power_of_ten >= 0 ? written * exact_power_of_ten(power_of_ten) : written / exact_power_of_ten(-power_of_ten);
}

double Unit::from_si(double si) const {
  return power_of_ten >= 0 ? si / exact_power_of_ten(power_of_ten) : si * exact_power_of_ten(-power_of_ten);
}

const std::vector<Unit>& units_of(Dimension dimension) {
  static const std::vector<Unit> none;
  static const std::vector<Unit> length{{"m", 0}, {"mm", -3}, {"um", -6}};
  static const std::vector<Unit> stress{{"Pa", 0}, {"kPa", 3}, {"MPa", 6}, {"GPa", 9}};
  static const std::vector<Unit> energy{{"J", 0}, {"mJ", -3}, {"uJ", -6}};
  static const std::vector<Unit> time{{"s", 0}, {"ms", -3}, {"us", -6}};
  static const std::vector<Unit> velocity{{"m_s", 0}, {"mm_s", -3}};
  static const std::vector<Unit> density{{"kg_m3", 0}, {"g_cm3", 3}};
  static const std::vector<Unit> acceleration{{"m_s2", 0}};
  static const std::vector<Unit> angular_velocity{{"rad_s", 0}};
  static const std::vector<Unit> velocity_per_stress{{"m_s_Pa", 0}, {"mm_s_MPa", -9}};
  switch (dimension) {
    case Dimension::none: return none;
    case Dimension::length: return length;
    case Dimension::stress: return stress;
    case Dimension::energy: return energy;
    case Dimension::time: return time;
    case Dimension::velocity: return velocity;
    case Dimension::density: return density;
    case Dimension::acceleration: return acceleration;
    case Dimension::angular_velocity: return angular_velocity;
    case Dimension::velocity_per_stress: return velocity_per_stress;
  }
  return none;
}

std::string_view dimension_name(Dimension dimension) {
  switch (dimension) {
    case Dimension::none: return "a dimensionless number";
    case Dimension::length: return "a length";
    case Dimension::stress: return "a stress";
    case Dimension::energy: return "an energy";
    case Dimension::time: return "a time";
    case Dimension::velocity: return "a velocity";
    case Dimension::density: return "a density";
    case Dimension::acceleration: return "an acceleration";
    case Dimension::angular_velocity: return "an angular velocity";
    case Dimension::velocity_per_stress: return "a velocity per stress";
  }
  return "a number";
}

std::string_view si_suffix(Dimension dimension) {
  const auto& units = units_of(dimension);
  return units.empty() ? std::string_view{} : units.front().suffix;
}

std::optional<Unit> find_unit(Dimension dimension, std::string_view suffix) {
  for (const auto& unit : units_of(dimension))
    if (unit.suffix == suffix) return unit;
  return std::nullopt;
}

std::optional<Dimension> dimension_of_suffix(std::string_view suffix) {
  static constexpr std::array all{Dimension::length,       Dimension::stress,  Dimension::energy,
                                  Dimension::time,         Dimension::velocity, Dimension::density,
                                  Dimension::acceleration, Dimension::angular_velocity,
                                  Dimension::velocity_per_stress};
  for (Dimension d : all)
    if (find_unit(d, suffix)) return d;
  return std::nullopt;
}

std::string spellings(std::string_view base, Dimension dimension) {
  const auto& units = units_of(dimension);
  if (units.empty()) return std::string(base);
  std::string text;
  for (std::size_t i = 0; i < units.size(); ++i) {
    if (i > 0) text += (i + 1 == units.size()) ? " or " : ", ";
    text += std::string(base) + "_" + std::string(units[i].suffix);
  }
  return text;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // One row of the dynamic-programming table is enough.
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      row[j] = std::min({above + 1, row[j - 1] + 1, substitution});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::optional<std::string> closest_match(std::string_view word, const std::vector<std::string>& candidates) {
  // Hostile input may hold a megabyte-long key; a typo of a known name is never that long, and the
  // quadratic distance must not run on it.
  if (word.size() > 64) return std::nullopt;
  const std::string* best = nullptr;
  std::size_t best_distance = 0;
  for (const auto& candidate : candidates) {
    const std::size_t d = edit_distance(word, candidate);
    if (best == nullptr || d < best_distance) {
      best = &candidate;
      best_distance = d;
    }
  }
  // A third of the word's length (at least 2) separates plausible typos from unrelated names.
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  if (best == nullptr || best_distance > limit) return std::nullopt;
  return *best;
}

}  // namespace pebbledem::io
