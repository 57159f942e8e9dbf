#pragma once
// The TOML schema of a run configuration: every section, key, unit dimension, allowed range and the
// RunConfig field it sets. One table serves the reader (parse and validate), the writer
// (describe_config) and the test that keeps docs/config.md complete, so the three cannot drift.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "io/units.h"
#include "scenario/config.h"

namespace pebbledem::io {

enum class ValueKind {
  real,     // a TOML integer or float, converted from the key's unit to SI
  count,    // a non-negative TOML integer (std::size_t field)
  seed,     // a non-negative TOML integer (std::uint64_t field)
  boolean,  // true / false
  text,     // a string (a path)
  choice,   // a string from a fixed list (an enum)
};

// Allowed values, checked in SI. Infinite bounds mean unbounded.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  // "> 0", "in (0.05, 1]", ">= 0", "in [1, 50000000]"; empty when unbounded.
  std::string describe() const;
};

// A field's value as the schema moves it: reals in SI, counts and seeds, booleans, strings (choices
// by name).
using ConfigValue = std::variant<double, std::uint64_t, bool, std::string>;

struct KeySpec {
  std::string_view name;  // base name; the key is name_<unit> for a dimensioned real
  ValueKind kind = ValueKind::real;
  Dimension dimension = Dimension::none;
  Range range;
  std::vector<std::string_view> choices;  // ValueKind::choice, in enum order
  std::function<ConfigValue(const scenario::RunConfig&)> get;
  std::function<void(scenario::RunConfig&, const ConfigValue&)> set;

  // The key as written in SI: "radius_m", "friction".
  std::string si_key() const;
};

struct SectionSpec {
  std::string_view name;  // "bed", ...
  std::vector<KeySpec> keys;

  const KeySpec* find(std::string_view base_name) const;
};

// The sections in the order of the RunConfig struct (and of describe_config's output).
const std::vector<SectionSpec>& config_schema();
const SectionSpec* find_section(std::string_view name);

}  // namespace pebbledem::io
