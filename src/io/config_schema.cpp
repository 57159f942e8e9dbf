#include "io/config_schema.h"

#include <fmt/format.h>

#include <cmath>
#include <type_traits>

namespace pebbledem::io {
namespace {

using scenario::RunConfig;

// A generic accessor works on both a const and a mutable RunConfig, so one lambda serves get and set.
#define PEBBLEDEM_FIELD(path) [](auto& c) -> auto& { return c.path; }

constexpr double kInf = std::numeric_limits<double>::infinity();

Range positive() { return {0.0, kInf, true, false}; }
Range non_negative() { return {0.0, kInf, false, false}; }
Range at_least(double lo) { return {lo, kInf, false, false}; }
Range closed(double lo, double hi) { return {lo, hi, false, false}; }
Range open(double lo, double hi) { return {lo, hi, true, true}; }
Range left_open(double lo, double hi) { return {lo, hi, true, false}; }
Range right_open(double lo, double hi) { return {lo, hi, false, true}; }
// Poisson's ratio of an isotropic solid lies strictly between -1 and 1/2.
Range poisson() { return open(-1.0, 0.5); }

template <class F>
KeySpec real(std::string_view name, Dimension dimension, Range range, F field) {
  KeySpec k;
  k.name = name;
  k.kind = ValueKind::real;
  k.dimension = dimension;
  k.range = range;
  k.get = [field](const RunConfig& c) { return ConfigValue{field(c)}; };
  k.set = [field](RunConfig& c, const ConfigValue& v) { field(c) = std::get<double>(v); };
  return k;
}

template <class F>
KeySpec integer(std::string_view name, ValueKind kind, Range range, F field) {
  KeySpec k;
  k.name = name;
  k.kind = kind;
  k.range = range;
  k.get = [field](const RunConfig& c) { return ConfigValue{static_cast<std::uint64_t>(field(c))}; };
  k.set = [field](RunConfig& c, const ConfigValue& v) {
    using T = std::remove_reference_t<decltype(field(c))>;
    field(c) = static_cast<T>(std::get<std::uint64_t>(v));
  };
  return k;
}

template <class F>
KeySpec boolean(std::string_view name, F field) {
  KeySpec k;
  k.name = name;
  k.kind = ValueKind::boolean;
  k.get = [field](const RunConfig& c) { return ConfigValue{field(c)}; };
  k.set = [field](RunConfig& c, const ConfigValue& v) { field(c) = std::get<bool>(v); };
  return k;
}

template <class F>
KeySpec text(std::string_view name, F field) {
  KeySpec k;
  k.name = name;
  k.kind = ValueKind::text;
  k.get = [field](const RunConfig& c) { return ConfigValue{field(c)}; };
  k.set = [field](RunConfig& c, const ConfigValue& v) { field(c) = std::get<std::string>(v); };
  return k;
}

// An enum field (names in enum order), or a std::string field restricted to the names.
template <class F>
KeySpec choice(std::string_view name, std::vector<std::string_view> names, F field) {
  KeySpec k;
  k.name = name;
  k.kind = ValueKind::choice;
  k.choices = names;
  k.get = [field, names](const RunConfig& c) {
    using T = std::remove_cvref_t<decltype(field(c))>;
    if constexpr (std::is_same_v<T, std::string>) {
      return ConfigValue{field(c)};
    } else {
      return ConfigValue{std::string(names.at(static_cast<std::size_t>(field(c))))};
    }
  };
  k.set = [field, names](RunConfig& c, const ConfigValue& v) {
    using T = std::remove_cvref_t<decltype(field(c))>;
    const auto& value = std::get<std::string>(v);
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] != value) continue;
      if constexpr (std::is_same_v<T, std::string>) {
        field(c) = value;
      } else {
        field(c) = static_cast<T>(i);
      }
      return;
    }
  };
  return k;
}

std::vector<SectionSpec> build_schema() {
  using D = Dimension;
  using K = ValueKind;
  std::vector<SectionSpec> s;
  s.push_back({"bed",
               {
                   integer("n_pebbles", K::count, closed(1, 50'000'000), PEBBLEDEM_FIELD(bed.n_pebbles)),
                   real("radius", D::length, positive(), PEBBLEDEM_FIELD(bed.radius_m)),
                   choice("radius_distribution", {"constant", "gaussian"}, PEBBLEDEM_FIELD(bed.radius_distribution)),
                   real("radius_sigma", D::length, non_negative(), PEBBLEDEM_FIELD(bed.radius_sigma_m)),
                   real("half_width_x", D::length, positive(), PEBBLEDEM_FIELD(bed.half_width_x_m)),
                   real("half_width_y", D::length, positive(), PEBBLEDEM_FIELD(bed.half_width_y_m)),
                   boolean("periodic_x", PEBBLEDEM_FIELD(bed.periodic_x)),
               }});
  s.push_back({"material",
               {
                   choice("preset", {"li4sio4", "li2tio3", "custom"}, PEBBLEDEM_FIELD(material.preset)),
                   real("E_bulk", D::stress, positive(), PEBBLEDEM_FIELD(material.E_bulk_Pa)),
                   real("poisson_ratio", D::none, poisson(), PEBBLEDEM_FIELD(material.poisson_ratio)),
                   real("density", D::density, positive(), PEBBLEDEM_FIELD(material.density_kg_m3)),
               }});
  s.push_back({"modulus",
               {
                   choice("distribution", {"constant", "classes", "continuous"}, PEBBLEDEM_FIELD(modulus.distribution)),
                   real("E", D::stress, positive(), PEBBLEDEM_FIELD(modulus.E_Pa)),
                   real("weibull_shape", D::none, positive(), PEBBLEDEM_FIELD(modulus.weibull_shape)),
                   real("weibull_scale", D::stress, non_negative(), PEBBLEDEM_FIELD(modulus.weibull_scale_Pa)),
                   real("weibull_mean", D::stress, non_negative(), PEBBLEDEM_FIELD(modulus.weibull_mean_Pa)),
                   integer("classes", K::count, closed(1, 100'000), PEBBLEDEM_FIELD(modulus.classes)),
                   real("truncate_kappa", D::none, non_negative(), PEBBLEDEM_FIELD(modulus.truncate_kappa)),
                   text("from_fit", PEBBLEDEM_FIELD(modulus.from_fit)),
               }});
  s.push_back({"strength",
               {
                   real("weibull_shape", D::none, positive(), PEBBLEDEM_FIELD(strength.weibull_shape)),
                   real("weibull_scale", D::energy, positive(), PEBBLEDEM_FIELD(strength.weibull_scale_J)),
                   text("from_fit", PEBBLEDEM_FIELD(strength.from_fit)),
                   choice("lab_energy_per_contact", {"total", "half"}, PEBBLEDEM_FIELD(strength.lab_energy_per_contact)),
                   integer("draws", K::count, closed(1, 1'000'000), PEBBLEDEM_FIELD(strength.draws)),
                   choice("during_loading", {"none", "remove", "soften"}, PEBBLEDEM_FIELD(strength.during_loading)),
                   real("softened_modulus", D::stress, positive(), PEBBLEDEM_FIELD(strength.softened_modulus_Pa)),
               }});
  s.push_back({"contact",
               {
                   real("friction", D::none, non_negative(), PEBBLEDEM_FIELD(contact.friction)),
                   real("wall_friction", D::none, non_negative(), PEBBLEDEM_FIELD(contact.wall_friction)),
                   // LIGGGHTS's hertz model diverges for e <= 0.05; keep the two codes comparable.
                   real("restitution", D::none, left_open(0.05, 1.0), PEBBLEDEM_FIELD(contact.restitution)),
                   real("rolling_friction", D::none, non_negative(), PEBBLEDEM_FIELD(contact.rolling_friction)),
                   boolean("limit_force", PEBBLEDEM_FIELD(contact.limit_force)),
               }});
  s.push_back({"walls",
               {
                   real("E", D::stress, positive(), PEBBLEDEM_FIELD(walls.E_Pa)),
                   real("poisson_ratio", D::none, poisson(), PEBBLEDEM_FIELD(walls.poisson_ratio)),
               }});
  s.push_back({"pack",
               {
                   choice("method", {"compaction", "pour"}, PEBBLEDEM_FIELD(pack.method)),
                   // Random close packing of equal spheres cannot pass the FCC limit pi/sqrt(18) = 0.7405.
                   real("target_packing_fraction", D::none, open(0.0, 0.74), PEBBLEDEM_FIELD(pack.target_packing_fraction)),
                   real("insertion_expansion", D::none, at_least(1.0), PEBBLEDEM_FIELD(pack.insertion_expansion)),
                   real("compaction_time", D::time, positive(), PEBBLEDEM_FIELD(pack.compaction_time_s)),
                   real("jamming_stress", D::stress, positive(), PEBBLEDEM_FIELD(pack.jamming_stress_Pa)),
                   real("lid_speed", D::velocity, positive(), PEBBLEDEM_FIELD(pack.lid_speed_m_s)),
                   real("kinetic_energy_per_pebble", D::energy, positive(), PEBBLEDEM_FIELD(pack.kinetic_energy_per_pebble_J)),
                   real("max_relaxation_time", D::time, positive(), PEBBLEDEM_FIELD(pack.max_relaxation_time_s)),
                   real("local_damping", D::none, right_open(0.0, 1.0), PEBBLEDEM_FIELD(pack.local_damping)),
                   boolean("affine_neighbor_reference", PEBBLEDEM_FIELD(pack.affine_neighbor_reference)),
                   integer("seed", K::seed, non_negative(), PEBBLEDEM_FIELD(pack.seed)),
               }});
  s.push_back({"load",
               {
                   choice("mode", {"cycle", "servo", "none"}, PEBBLEDEM_FIELD(load.mode)),
                   real("max_stress", D::stress, positive(), PEBBLEDEM_FIELD(load.max_stress_Pa)),
                   real("platen_velocity", D::velocity, positive(), PEBBLEDEM_FIELD(load.platen_velocity_m_s)),
                   real("seating_stress", D::stress, non_negative(), PEBBLEDEM_FIELD(load.seating_stress_Pa)),
                   real("seating_confirm_factor", D::none, at_least(1.0), PEBBLEDEM_FIELD(load.seating_confirm_factor)),
                   real("servo_stress", D::stress, positive(), PEBBLEDEM_FIELD(load.servo_stress_Pa)),
                   real("servo_gain", D::velocity_per_stress, non_negative(), PEBBLEDEM_FIELD(load.servo_gain_m_s_Pa)),
                   real("hold_time", D::time, positive(), PEBBLEDEM_FIELD(load.hold_time_s)),
                   real("duration", D::time, non_negative(), PEBBLEDEM_FIELD(load.duration_s)),
               }});
  s.push_back({"time",
               {
                   real("timestep", D::time, non_negative(), PEBBLEDEM_FIELD(time.timestep_s)),
                   real("safety_factor", D::none, left_open(0.0, 1.0), PEBBLEDEM_FIELD(time.safety_factor)),
                   real("gravity", D::acceleration, non_negative(), PEBBLEDEM_FIELD(time.gravity_m_s2)),
                   real("skin_fraction", D::none, positive(), PEBBLEDEM_FIELD(time.skin_fraction)),
                   real("max_overlap_fraction", D::none, left_open(0.0, 1.0), PEBBLEDEM_FIELD(time.max_overlap_fraction)),
                   integer("stability_check_steps", K::count, closed(0, 1'000'000'000), PEBBLEDEM_FIELD(time.stability_check_steps)),
                   real("stability_safety_factor", D::none, left_open(0.0, 1.0), PEBBLEDEM_FIELD(time.stability_safety_factor)),
               }});
  s.push_back({"output",
               {
                   integer("stress_rows", K::count, closed(1, 10'000'000), PEBBLEDEM_FIELD(output.stress_rows)),
                   integer("vtu_snapshots", K::count, closed(0, 100'000), PEBBLEDEM_FIELD(output.vtu_snapshots)),
                   real("checkpoint_interval", D::time, non_negative(), PEBBLEDEM_FIELD(output.checkpoint_interval_s)),
               }});
  s.push_back({"parallel",
               {
                   choice("balance", {"time", "count"}, PEBBLEDEM_FIELD(parallel.balance)),
                   real("max_imbalance", D::none, at_least(1.0), PEBBLEDEM_FIELD(parallel.max_imbalance)),
                   integer("grid_x", K::count, closed(0, 1'000'000), PEBBLEDEM_FIELD(parallel.grid_x)),
                   integer("grid_y", K::count, closed(0, 1'000'000), PEBBLEDEM_FIELD(parallel.grid_y)),
                   integer("grid_z", K::count, closed(0, 1'000'000), PEBBLEDEM_FIELD(parallel.grid_z)),
                   boolean("split_periodic", PEBBLEDEM_FIELD(parallel.split_periodic)),
                   integer("time_blocks", K::count, closed(0, 4096), PEBBLEDEM_FIELD(parallel.time_blocks)),
               }});
  return s;
}

#undef PEBBLEDEM_FIELD

}  // namespace

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return fmt::format("in {}{}, {}{}", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']');
  if (has_lo) return fmt::format("{} {}", lo_open ? ">" : ">=", lo);
  if (has_hi) return fmt::format("{} {}", hi_open ? "<" : "<=", hi);
  return {};
}

std::string KeySpec::si_key() const {
  if (dimension == Dimension::none) return std::string(name);
  return std::string(name) + "_" + std::string(si_suffix(dimension));
}

const KeySpec* SectionSpec::find(std::string_view base_name) const {
  for (const auto& key : keys)
    if (key.name == base_name) return &key;
  return nullptr;
}

const std::vector<SectionSpec>& config_schema() {
  static const std::vector<SectionSpec> schema = build_schema();
  return schema;
}

const SectionSpec* find_section(std::string_view name) {
  for (const auto& section : config_schema())
    if (section.name == name) return &section;
  return nullptr;
}

}  // namespace pebbledem::io
