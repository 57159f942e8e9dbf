#pragma once
// Run configurations in TOML. Sections mirror scenario::RunConfig ([bed] [material] [modulus]
// [strength] [contact] [walls] [pack] [load] [time] [output]); every dimensioned key carries its
// unit as a suffix (radius_mm, max_stress_MPa) and any unit of that dimension is accepted and
// converted to SI. Unknown keys, wrong types and out-of-range values are InputErrors of one line
// naming the file, line, `[section] key` and what was expected. docs/config.md lists every key.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "scenario/config.h"

namespace pebbledem::io {

// A config is a page of text; anything larger is not one.
inline constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;

// Reads and validates a config file; RunConfig::source is the path as given.
scenario::RunConfig read_config(const std::filesystem::path& path);
// The same from text; `source` names it in messages and in RunConfig::source.
scenario::RunConfig parse_config(std::string_view toml_text, std::string source);

// The effective configuration as TOML in SI units, every key written out: parse_config of it gives
// back the same configuration, bit for bit. For summaries and provenance.
std::string describe_config(const scenario::RunConfig& config);

}  // namespace pebbledem::io
