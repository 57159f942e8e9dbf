#include "io/config_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <toml++/toml.h>

#include "common/error.h"
#include "io/config_schema.h"
#include "io/table_reader.h"
#include "io/units.h"
#include "physics/materials.h"

namespace pebbledem::io {
namespace {

using scenario::RunConfig;

constexpr std::size_t kMaxTextValue = 4096;  // a path, never a document

// Messages stay on one line even when they quote hostile input.
std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(std::min<std::size_t>(text.size(), 200));
  for (char c : text) {
    if (out.size() >= 200) {
      out += "...";
      break;
    }
    out.push_back(static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c);
  }
  return out;
}

std::string_view type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

// What a key of this spec accepts, for "expected ..." in messages.
std::string expectation(const KeySpec& spec) {
  switch (spec.kind) {
    case ValueKind::real: {
      std::string what = spec.dimension == Dimension::none ? "a number" : std::string(dimension_name(spec.dimension));
      const std::string range = spec.range.describe();
      return range.empty() ? what : what + " " + range;
    }
    case ValueKind::count:
    case ValueKind::seed: {
      const std::string range = spec.range.describe();
      return range.empty() ? "an integer" : "an integer " + range;
    }
    case ValueKind::boolean: return "true or false";
    case ValueKind::text: return "a string";
    case ValueKind::choice: {
      std::string list;
      for (std::size_t i = 0; i < spec.choices.size(); ++i)
        list += (i ? ", \"" : "\"") + std::string(spec.choices[i]) + "\"";
      return "one of " + list;
    }
  }
  return "a value";
}

std::string show(const toml::node& node) {
  if (auto v = node.as_integer()) return std::to_string(v->get());
  if (auto v = node.as_floating_point()) return fmt::format("{}", v->get());
  if (auto v = node.as_boolean()) return v->get() ? "true" : "false";
  if (auto v = node.as_string()) return "\"" + one_line(v->get()) + "\"";
  return std::string(type_name(node));
}

// A key written in the file, matched to its spec: the unit it was written in and where.
struct Given {
  std::size_t line = 0;
  std::string key;     // as written, e.g. "radius_mm"
  Unit unit;           // it was written in
};

class ConfigParser {
 public:
  explicit ConfigParser(std::string source) : source_(std::move(source)) {}

  RunConfig parse(const toml::table& root) {
    RunConfig config;
    config.source = source_;
    check_sections(root);
    // The preset sets the material before explicit keys override it, whatever their order.
    if (const toml::table* material = root["material"].as_table())
      if (const toml::node* preset = material->get("preset")) apply_preset(config, *preset);
    for (const auto& section : config_schema())
      if (const toml::table* table = root[section.name].as_table()) read_section(config, section, *table);
    derive_defaults(config);
    check_consistency(config);
    return config;
  }

 private:
  std::string where(const toml::node& node) const {
    const auto line = node.source().begin.line;
    return line > 0 ? fmt::format("{}:{}: ", source_, line) : source_ + ": ";
  }
  std::string where(std::size_t line) const {
    return line > 0 ? fmt::format("{}:{}: ", source_, line) : source_ + ": ";
  }
  [[noreturn]] void fail_key(const toml::node& node, std::string_view section, std::string_view key,
                             const std::string& message) const {
    throw InputError(where(node) + "[" + std::string(section) + "] " + one_line(key) + ": " + message);
  }

  // Which section owns this exact key, for "'E_bulk_Pa' belongs in [material]".
  static const SectionSpec* owner_of(std::string_view key) {
    for (const auto& section : config_schema())
      for (const auto& spec : section.keys) {
        if (spec.dimension == Dimension::none ? key == spec.name : false) return &section;
        for (const auto& unit : units_of(spec.dimension))
          if (key == std::string(spec.name) + "_" + std::string(unit.suffix)) return &section;
      }
    return nullptr;
  }

  void check_sections(const toml::table& root) const {
    std::vector<std::string> names;
    for (const auto& section : config_schema()) names.emplace_back(section.name);
    for (auto&& [key, node] : root) {
      const std::string name(key.str());
      if (find_section(name) != nullptr) {
        if (!node.is_table())
          throw InputError(where(node) + "[" + name + "] must be a section (a table), got " + std::string(type_name(node)));
        continue;
      }
      if (node.is_table()) {
        std::string message = where(node) + "unknown section [" + one_line(name) + "]";
        if (auto guess = closest_match(name, names)) message += "; did you mean [" + *guess + "]?";
        throw InputError(message);
      }
      if (const SectionSpec* owner = owner_of(name))
        throw InputError(where(node) + "key '" + name + "' outside any section; it belongs in [" +
                         std::string(owner->name) + "]");
      throw InputError(where(node) + "unknown top-level key '" + one_line(name) +
                       "'; keys belong in a section such as [bed]");
    }
  }

  void apply_preset(RunConfig& config, const toml::node& node) {
    const SectionSpec& section = *find_section("material");
    const KeySpec& spec = *section.find("preset");
    const ConfigValue value = read_value(section, spec, "preset", Unit{}, node);
    const auto& name = std::get<std::string>(value);
    if (auto material = physics::find_material(name)) {
      config.material.E_bulk_Pa = material->E_bulk_Pa;
      config.material.poisson_ratio = material->poisson_ratio;
      config.material.density_kg_m3 = material->density_kg_m3;
    }
    config.material.preset = name;
  }

  // The spec this key names and the unit it is written in, or nullopt.
  static std::optional<std::pair<const KeySpec*, Unit>> match(const SectionSpec& section, std::string_view key) {
    for (const auto& spec : section.keys) {
      if (spec.dimension == Dimension::none) {
        if (key == spec.name) return std::pair{&spec, Unit{"", 0}};
        continue;
      }
      if (key.size() > spec.name.size() + 1 && key.substr(0, spec.name.size()) == spec.name &&
          key[spec.name.size()] == '_')
        if (auto unit = find_unit(spec.dimension, key.substr(spec.name.size() + 1))) return std::pair{&spec, *unit};
    }
    return std::nullopt;
  }

  [[noreturn]] void unknown_key(const SectionSpec& section, std::string_view key, const toml::node& node) const {
    const std::string prefix = where(node) + "[" + std::string(section.name) + "] ";
    if (const SectionSpec* owner = owner_of(key))
      throw InputError(prefix + "key '" + std::string(key) + "' belongs in [" + std::string(owner->name) + "]");
    for (const auto& spec : section.keys) {
      if (spec.dimension != Dimension::none && key == spec.name)
        throw InputError(prefix + std::string(key) + ": " + std::string(dimension_name(spec.dimension)) +
                         " needs its unit as a suffix: " + spellings(spec.name, spec.dimension));
      const std::string stem = std::string(spec.name) + "_";
      if (key.size() <= stem.size() || key.substr(0, stem.size()) != stem) continue;
      if (auto other = dimension_of_suffix(key.substr(stem.size()))) {
        if (spec.dimension == Dimension::none)
          throw InputError(prefix + std::string(key) + ": " + std::string(spec.name) +
                           " is dimensionless; write it as '" + std::string(spec.name) + "'");
        if (*other != spec.dimension)
          throw InputError(prefix + std::string(key) + ": " + std::string(spec.name) + " is " +
                           std::string(dimension_name(spec.dimension)) + ", not " +
                           std::string(dimension_name(*other)) + "; write " + spellings(spec.name, spec.dimension));
      }
    }
    std::vector<std::string> candidates;
    for (const auto& spec : section.keys) {
      if (spec.dimension == Dimension::none) candidates.emplace_back(spec.name);
      for (const auto& unit : units_of(spec.dimension))
        candidates.push_back(std::string(spec.name) + "_" + std::string(unit.suffix));
    }
    std::string message = prefix + "unknown key '" + one_line(key) + "'";
    if (auto guess = closest_match(key, candidates)) throw InputError(message + "; did you mean '" + *guess + "'?");
    message += "; known keys:";
    for (const auto& spec : section.keys) {
      message += ' ';
      message += spec.si_key();
    }
    throw InputError(message);
  }

  ConfigValue read_value(const SectionSpec& section, const KeySpec& spec, std::string_view key, const Unit& unit,
                         const toml::node& node) const {
    const auto wrong_type = [&] {
      fail_key(node, section.name, key, "expected " + expectation(spec) + ", got " + std::string(type_name(node)));
    };
    switch (spec.kind) {
      case ValueKind::real: {
        double written = 0.0;
        if (auto i = node.as_integer()) {
          written = static_cast<double>(i->get());
        } else if (auto f = node.as_floating_point()) {
          written = f->get();
        } else {
          wrong_type();
        }
        const double si = unit.to_si(written);
        if (!std::isfinite(written) || !std::isfinite(si))
          fail_key(node, section.name, key, "expected a finite number, got " + show(node));
        if (!spec.range.contains(si)) fail_key(node, section.name, key, "expected " + expectation(spec) + ", got " + show(node));
        return si;
      }
      case ValueKind::count:
      case ValueKind::seed: {
        auto i = node.as_integer();
        if (!i) wrong_type();
        const std::int64_t v = i->get();
        if (v < 0 || !spec.range.contains(static_cast<double>(v)))
          fail_key(node, section.name, key, "expected " + expectation(spec) + ", got " + show(node));
        return static_cast<std::uint64_t>(v);
      }
      case ValueKind::boolean: {
        auto b = node.as_boolean();
        if (!b) wrong_type();
        return b->get();
      }
      case ValueKind::text: {
        auto s = node.as_string();
        if (!s) wrong_type();
        const std::string& v = s->get();
        if (v.size() > kMaxTextValue)
          fail_key(node, section.name, key, fmt::format("expected a path of at most {} characters", kMaxTextValue));
        if (std::any_of(v.begin(), v.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
          fail_key(node, section.name, key, "expected a path without control characters");
        return v;
      }
      case ValueKind::choice: {
        auto s = node.as_string();
        if (!s) wrong_type();
        const std::string& v = s->get();
        if (std::find(spec.choices.begin(), spec.choices.end(), v) == spec.choices.end())
          fail_key(node, section.name, key, "expected " + expectation(spec) + ", got " + show(node));
        return v;
      }
    }
    wrong_type();
    return {};
  }

  void read_section(RunConfig& config, const SectionSpec& section, const toml::table& table) {
    for (auto&& [toml_key, node] : table) {
      const std::string_view key = toml_key.str();
      auto matched = match(section, key);
      if (!matched) unknown_key(section, key, node);
      const auto& [spec, unit] = *matched;
      const std::string id = std::string(section.name) + "." + std::string(spec->name);
      const std::size_t line = node.source().begin.line;
      if (auto previous = given_.find(id); previous != given_.end()) {
        // Tables iterate by key, not by line: report at the later of the two.
        Given first = previous->second;
        Given second{line, std::string(key), unit};
        if (second.line < first.line) std::swap(first, second);
        throw InputError(where(second.line) + "[" + std::string(section.name) + "] " + second.key + ": " +
                         std::string(spec->name) + " is already given as " + first.key + " on line " +
                         std::to_string(first.line) + "; give it once");
      }
      given_[id] = Given{line, std::string(key), unit};
      const ConfigValue value = read_value(section, *spec, key, unit, node);
      if (section.name == "material" && spec->name == "preset") continue;  // applied first
      spec->set(config, value);
    }
  }

  const Given* given(std::string_view section, std::string_view base) const {
    auto it = given_.find(std::string(section) + "." + std::string(base));
    return it == given_.end() ? nullptr : &it->second;
  }

  // Defaults that the paper states relative to other quantities follow them when those are changed.
  void derive_defaults(RunConfig& config) const {
    const double r = config.bed.radius_m;
    if (!given("bed", "radius_sigma")) config.bed.radius_sigma_m = r / 15.0;
    if (!given("bed", "half_width_x")) config.bed.half_width_x_m = 20.0 * r;
    if (!given("bed", "half_width_y")) config.bed.half_width_y_m = 15.0 * r;
    if (!given("modulus", "E")) config.modulus.E_Pa = config.material.E_bulk_Pa;
  }

  // "[bed] radius_sigma_mm: expected ..., got ..." in the unit the user wrote, on the line they wrote.
  [[noreturn]] void fail_given(const Given& g, std::string_view section, const std::string& expected,
                               double value_si) const {
    throw InputError(where(g.line) + "[" + std::string(section) + "] " + g.key + ": expected " + expected +
                     fmt::format(", got {}", g.unit.from_si(value_si)));
  }
  std::string in_unit(const Given& g, double si) const { return fmt::format("{}", g.unit.from_si(si)); }

  void check_consistency(const RunConfig& config) const {
    const auto& bed = config.bed;
    const bool gaussian = bed.radius_distribution == scenario::RadiusDistribution::gaussian;
    if (gaussian) {
      if (const Given* g = given("bed", "radius_sigma"); g && !(bed.radius_sigma_m < bed.radius_m / 3.0))
        fail_given(*g, "bed",
                   "less than radius/3 = " + in_unit(*g, bed.radius_m / 3.0) +
                       " (the Gaussian is cut at 3 sigma and every radius must stay positive)",
                   bed.radius_sigma_m);
    }
    const double max_radius = bed.radius_m + (gaussian ? 3.0 * bed.radius_sigma_m : 0.0);
    for (const auto* base : {"half_width_x", "half_width_y"}) {
      const double value = std::string_view(base) == "half_width_x" ? bed.half_width_x_m : bed.half_width_y_m;
      if (value > max_radius) continue;
      if (const Given* g = given("bed", base))
        fail_given(*g, "bed", "more than the largest radius " + in_unit(*g, max_radius) + " (a pebble must fit)", value);
      throw InputError(source_ + ": [bed] " + base + " (derived from the radius) is too small for the radius");
    }

    if (config.material.preset == "custom") {
      std::string missing;
      for (const auto* base : {"E_bulk", "poisson_ratio", "density"})
        if (!given("material", base)) missing += (missing.empty() ? "" : ", ") + find_section("material")->find(base)->si_key();
      if (!missing.empty())
        throw InputError(where(given("material", "preset")->line) +
                         "[material] preset: \"custom\" needs E_bulk, poisson_ratio and density; missing " + missing);
    }

    const auto& modulus = config.modulus;
    const Given* scale = given("modulus", "weibull_scale");
    const Given* mean = given("modulus", "weibull_mean");
    if (scale && mean && modulus.weibull_scale_Pa > 0.0 && modulus.weibull_mean_Pa > 0.0) {
      const Given& later = scale->line > mean->line ? *scale : *mean;
      const Given& earlier = scale->line > mean->line ? *mean : *scale;
      throw InputError(where(later.line) + "[modulus] " + later.key + ": give the Weibull scale or the mean, not both (" +
                       earlier.key + " is on line " + std::to_string(earlier.line) + ")");
    }
    if (modulus.distribution != scenario::ModulusDistribution::constant && modulus.from_fit.empty() &&
        modulus.weibull_scale_Pa <= 0.0 && modulus.weibull_mean_Pa <= 0.0) {
      const Given* g = scale ? scale : mean;
      throw InputError(where(g ? g->line : 0) +
                       "[modulus] a distributed modulus needs weibull_scale or weibull_mean > 0, or from_fit");
    }

    const auto& load = config.load;
    // Seating is fixed once the stress reaches seating_confirm_factor x seating_stress
    // (scenario/seating.h): the loading's top stress must lie above that, or the run never seats.
    const bool loads = load.mode == scenario::LoadMode::cycle || load.mode == scenario::LoadMode::servo;
    const bool cycle = load.mode == scenario::LoadMode::cycle;
    const double top_Pa = cycle ? load.max_stress_Pa : load.servo_stress_Pa, factor = load.seating_confirm_factor;
    const std::string top = cycle ? "max_stress" : "servo_stress";
    if (loads && !(factor * load.seating_stress_Pa < top_Pa)) {
      const std::string by = factor == 1.0 ? "" : fmt::format(" / seating_confirm_factor {}", factor);
      if (const Given* g = given("load", "seating_stress"))
        fail_given(*g, "load", "less than " + top + by + " = " + in_unit(*g, top_Pa / factor), load.seating_stress_Pa);
      if (const Given* g = given("load", "seating_confirm_factor"); g && top_Pa > load.seating_stress_Pa)  // (a factor could mend it)
        fail_given(*g, "load", fmt::format("less than {} / seating_stress = {}", top, top_Pa / load.seating_stress_Pa), factor);
      if (const Given* g = given("load", top))
        fail_given(*g, "load",
                   "more than " + (factor == 1.0 ? std::string() : fmt::format("seating_confirm_factor {} x ", factor)) +
                       "seating_stress = " + in_unit(*g, factor * load.seating_stress_Pa),
                   top_Pa);
      throw InputError(source_ + ": [load] seating_confirm_factor x seating_stress must be less than " + top);
    }
    if (load.mode == scenario::LoadMode::none && !(load.duration_s > 0.0)) {
      const Given* g = given("load", "duration");
      throw InputError(where(g ? g->line : given("load", "mode")->line) +
                       "[load] mode \"none\" needs duration_s > 0 (the simulated time)");
    }
  }

  std::string source_;
  std::map<std::string, Given> given_;  // "section.base" -> where and how it was written
};

// TOML basic string with the escapes TOML requires.
std::string quote(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\u{:04X}", static_cast<unsigned>(u));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Shortest text that reads back to the same double (TOML accepts "1e-12", "0.00025", "9e+10").
std::string exact(double value) {
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : fmt::format("{}", value);
}

}  // namespace

RunConfig parse_config(std::string_view toml_text, std::string source) {
  if (toml_text.size() > kMaxConfigBytes)
    throw InputError(fmt::format("{}: config is {} bytes, above the limit of {}", source, toml_text.size(), kMaxConfigBytes));
  toml::table root;
  try {
    root = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: {}", source, e.source().begin.line, e.source().begin.column,
                                 one_line(e.description())));
  }
  return ConfigParser(std::move(source)).parse(root);
}

RunConfig read_config(const std::filesystem::path& path) {
  return parse_config(read_text_file(path, kMaxConfigBytes), path.string());
}

std::string describe_config(const RunConfig& config) {
  std::string out = "# Effective configuration, SI units";
  if (!config.source.empty()) out += "; read from " + one_line(config.source);
  out += "\n";
  for (const auto& section : config_schema()) {
    out += "\n[" + std::string(section.name) + "]\n";
    for (const auto& spec : section.keys) {
      const ConfigValue value = spec.get(config);
      out += spec.si_key() + " = ";
      if (const double* d = std::get_if<double>(&value)) out += exact(*d);
      if (const std::uint64_t* n = std::get_if<std::uint64_t>(&value)) out += std::to_string(*n);
      if (const bool* b = std::get_if<bool>(&value)) out += *b ? "true" : "false";
      if (const std::string* s = std::get_if<std::string>(&value)) out += quote(*s);
      out += "\n";
    }
  }
  return out;
}

}  // namespace pebbledem::io
