#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "io/config_reader.h"
#include "io/config_schema.h"
#include "io/table_reader.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace io_config_reader_test {

using namespace pebbledem;
using scenario::RunConfig;

namespace {

RunConfig parse(const std::string& text) { return io::parse_config(text, "cfg.toml"); }

// The InputError message of parsing `text`, or a test failure when it parses.
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError for:\n" << text;
  return {};
}

// Every pair of [section] key value pairs of two configs, compared exactly through the schema.
void expect_same(const RunConfig& a, const RunConfig& b) {
  for (const auto& section : io::config_schema())
    for (const auto& key : section.keys)
      EXPECT_TRUE(key.get(a) == key.get(b)) << "[" << section.name << "] " << key.name;
}

}  // namespace

TEST(ConfigReader, EmptyConfigGivesThePaperDefaults) {
  const RunConfig parsed = parse("");
  RunConfig defaults;
  defaults.source = "cfg.toml";
  expect_same(parsed, defaults);
  EXPECT_EQ(io::describe_config(parsed), io::describe_config(defaults));
  EXPECT_EQ(parsed.bed.n_pebbles, 8000u);
  EXPECT_EQ(parsed.bed.radius_m, 0.25e-3);
  EXPECT_EQ(parsed.modulus.E_Pa, 90e9);
  EXPECT_EQ(parsed.source, "cfg.toml");
}

TEST(ConfigReader, ConvertsEveryUnitToSi) {
  const RunConfig c = parse(R"(
[bed]
radius_um = 300
radius_sigma_mm = 0.01
half_width_x_mm = 6
half_width_y_m = 0.004
[material]
density_g_cm3 = 2.4
E_bulk_GPa = 100
[modulus]
weibull_mean_GPa = 49
[strength]
weibull_scale_uJ = 23.5
softened_modulus_kPa = 1
[pack]
compaction_time_ms = 2
kinetic_energy_per_pebble_mJ = 1e-9
[load]
max_stress_MPa = 6
platen_velocity_mm_s = 20
seating_stress_kPa = 5
servo_gain_mm_s_MPa = 2
hold_time_us = 500
[time]
timestep_us = 0.05
gravity_m_s2 = 9.5
[output]
checkpoint_interval_ms = 1500
)");
  EXPECT_DOUBLE_EQ(c.bed.radius_m, 3e-4);
  EXPECT_DOUBLE_EQ(c.bed.radius_sigma_m, 1e-5);
  EXPECT_DOUBLE_EQ(c.bed.half_width_x_m, 6e-3);
  EXPECT_DOUBLE_EQ(c.bed.half_width_y_m, 4e-3);
  EXPECT_DOUBLE_EQ(c.material.density_kg_m3, 2400.0);
  EXPECT_DOUBLE_EQ(c.material.E_bulk_Pa, 100e9);
  EXPECT_DOUBLE_EQ(c.modulus.weibull_mean_Pa, 49e9);
  EXPECT_DOUBLE_EQ(c.strength.weibull_scale_J, 23.5e-6);
  EXPECT_DOUBLE_EQ(c.strength.softened_modulus_Pa, 1e3);
  EXPECT_DOUBLE_EQ(c.pack.compaction_time_s, 2e-3);
  EXPECT_DOUBLE_EQ(c.pack.kinetic_energy_per_pebble_J, 1e-12);
  EXPECT_DOUBLE_EQ(c.load.max_stress_Pa, 6e6);
  EXPECT_DOUBLE_EQ(c.load.platen_velocity_m_s, 0.02);
  EXPECT_DOUBLE_EQ(c.load.seating_stress_Pa, 5e3);
  EXPECT_DOUBLE_EQ(c.load.servo_gain_m_s_Pa, 2e-9);
  EXPECT_DOUBLE_EQ(c.load.hold_time_s, 5e-4);
  EXPECT_DOUBLE_EQ(c.time.timestep_s, 5e-8);
  EXPECT_DOUBLE_EQ(c.time.gravity_m_s2, 9.5);
  EXPECT_DOUBLE_EQ(c.output.checkpoint_interval_s, 1.5);
}

TEST(ConfigReader, ReadsEnumsBooleansCountsAndStrings) {
  const RunConfig c = parse(R"(
[bed]
n_pebbles = 12
radius_distribution = "gaussian"
periodic_x = true
[modulus]
distribution = "classes"
classes = 7
from_fit = "fit/summary.json"
[strength]
lab_energy_per_contact = "half"
during_loading = "soften"
draws = 50
[contact]
limit_force = true
friction = 0.3
[pack]
method = "pour"
seed = 18446744073709551
[load]
mode = "servo"
)");
  EXPECT_EQ(c.bed.n_pebbles, 12u);
  EXPECT_EQ(c.bed.radius_distribution, scenario::RadiusDistribution::gaussian);
  EXPECT_TRUE(c.bed.periodic_x);
  EXPECT_EQ(c.modulus.distribution, scenario::ModulusDistribution::classes);
  EXPECT_EQ(c.modulus.classes, 7u);
  EXPECT_EQ(c.modulus.from_fit, "fit/summary.json");
  EXPECT_EQ(c.strength.lab_energy_per_contact, "half");
  EXPECT_EQ(c.strength.during_loading, scenario::CrushResponse::soften);
  EXPECT_EQ(c.strength.draws, 50u);
  EXPECT_TRUE(c.contact.limit_force);
  EXPECT_DOUBLE_EQ(c.contact.friction, 0.3);
  EXPECT_EQ(c.pack.method, scenario::PackMethod::pour);
  EXPECT_EQ(c.pack.seed, 18446744073709551u);
  EXPECT_EQ(c.load.mode, scenario::LoadMode::servo);
}

TEST(ConfigReader, PresetSetsMaterialAndModulusFollowsBulk) {
  const RunConfig c = parse("[material]\npreset = \"li2tio3\"\n");
  EXPECT_EQ(c.material.preset, "li2tio3");
  EXPECT_EQ(c.material.E_bulk_Pa, 124e9);
  EXPECT_EQ(c.material.poisson_ratio, 0.24);
  EXPECT_EQ(c.material.density_kg_m3, 3430.0);
  EXPECT_EQ(c.modulus.E_Pa, 124e9);
}

TEST(ConfigReader, ExplicitKeysOverrideThePresetWhateverTheirOrder) {
  // "density" sorts before "preset": the preset must still be applied first.
  const RunConfig c = parse("[material]\ndensity_kg_m3 = 3000\npreset = \"li2tio3\"\n[modulus]\nE_GPa = 60\n");
  EXPECT_EQ(c.material.density_kg_m3, 3000.0);
  EXPECT_EQ(c.material.E_bulk_Pa, 124e9);
  EXPECT_DOUBLE_EQ(c.modulus.E_Pa, 60e9);
}

TEST(ConfigReader, ModulusDefaultsToAnExplicitBulkModulus) {
  const RunConfig c = parse("[material]\nE_bulk_GPa = 80\n");
  EXPECT_DOUBLE_EQ(c.modulus.E_Pa, 80e9);
}

TEST(ConfigReader, CustomPresetNeedsAllThreeProperties) {
  const std::string e = error_of("[material]\npreset = \"custom\"\nE_bulk_GPa = 80\n");
  EXPECT_NE(e.find("cfg.toml:2: [material] preset"), std::string::npos) << e;
  EXPECT_NE(e.find("missing poisson_ratio, density_kg_m3"), std::string::npos) << e;
  const RunConfig c = parse("[material]\npreset = \"custom\"\nE_bulk_GPa = 80\npoisson_ratio = 0.2\ndensity_kg_m3 = 2000\n");
  EXPECT_EQ(c.material.preset, "custom");
  EXPECT_DOUBLE_EQ(c.material.density_kg_m3, 2000.0);
}

TEST(ConfigReader, GeometryDefaultsFollowTheRadius) {
  const RunConfig c = parse("[bed]\nradius_mm = 1\n");
  EXPECT_DOUBLE_EQ(c.bed.half_width_x_m, 20e-3);
  EXPECT_DOUBLE_EQ(c.bed.half_width_y_m, 15e-3);
  EXPECT_DOUBLE_EQ(c.bed.radius_sigma_m, 1e-3 / 15.0);
}

TEST(ConfigReader, SyntaxErrorNamesFileLineAndColumn) {
  const std::string e = error_of("[bed]\nradius_mm = = 1\n");
  EXPECT_EQ(e.rfind("cfg.toml:2:", 0), 0u) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_GT(e.size(), std::string("cfg.toml:2:13: ").size()) << e;
  const std::string dup = error_of("[bed]\nradius_mm = 1\nradius_mm = 2\n");
  EXPECT_EQ(dup.rfind("cfg.toml:3:", 0), 0u) << dup;
}

TEST(ConfigReader, UnknownKeySuggestsTheClosest) {
  EXPECT_EQ(error_of("[contact]\n\nfricton = 0.2\n"),
            "cfg.toml:3: [contact] unknown key 'fricton'; did you mean 'friction'?");
  EXPECT_EQ(error_of("[bed]\nradius_cm = 1\n"), "cfg.toml:2: [bed] unknown key 'radius_cm'; did you mean 'radius_m'?");
  EXPECT_EQ(error_of("[walls]\ncolour = 1\n"),
            "cfg.toml:2: [walls] unknown key 'colour'; known keys: E_Pa poisson_ratio");
}

TEST(ConfigReader, UnknownSectionSuggestsTheClosest) {
  EXPECT_EQ(error_of("[contct]\nfriction = 0.2\n"), "cfg.toml:1: unknown section [contct]; did you mean [contact]?");
  EXPECT_EQ(error_of("[zzzzzzzz]\n"), "cfg.toml:1: unknown section [zzzzzzzz]");
  EXPECT_EQ(error_of("bed = 3\n"), "cfg.toml:1: [bed] must be a section (a table), got an integer");
  EXPECT_EQ(error_of("radius_mm = 3\n"), "cfg.toml:1: key 'radius_mm' outside any section; it belongs in [bed]");
  EXPECT_EQ(error_of("colour = 3\n"), "cfg.toml:1: unknown top-level key 'colour'; keys belong in a section such as [bed]");
  EXPECT_EQ(error_of("[bed.extra]\nx = 1\n"), "cfg.toml:1: [bed] unknown key 'extra'; known keys: n_pebbles radius_m "
                                                "radius_distribution radius_sigma_m half_width_x_m half_width_y_m periodic_x");
}

TEST(ConfigReader, UnitMistakesAreExplained) {
  EXPECT_EQ(error_of("[bed]\nradius = 1\n"),
            "cfg.toml:2: [bed] radius: a length needs its unit as a suffix: radius_m, radius_mm or radius_um");
  EXPECT_EQ(error_of("[bed]\nradius_MPa = 1\n"),
            "cfg.toml:2: [bed] radius_MPa: radius is a length, not a stress; write radius_m, radius_mm or radius_um");
  EXPECT_EQ(error_of("[contact]\nfriction_Pa = 1\n"),
            "cfg.toml:2: [contact] friction_Pa: friction is dimensionless; write it as 'friction'");
  EXPECT_EQ(error_of("[modulus]\nE_bulk_GPa = 1\n"), "cfg.toml:2: [modulus] key 'E_bulk_GPa' belongs in [material]");
}

TEST(ConfigReader, SameQuantityTwiceIsAnError) {
  EXPECT_EQ(error_of("[bed]\nradius_mm = 0.25\nn_pebbles = 10\nradius_m = 2.5e-4\n"),
            "cfg.toml:4: [bed] radius_m: radius is already given as radius_mm on line 2; give it once");
  EXPECT_EQ(error_of("[bed]\nradius_m = 2.5e-4\nradius_mm = 0.25\n"),
            "cfg.toml:3: [bed] radius_mm: radius is already given as radius_m on line 2; give it once");
}

TEST(ConfigReader, WrongTypesNameKeyLineAndExpectation) {
  EXPECT_EQ(error_of("[bed]\nradius_mm = \"big\"\n"), "cfg.toml:2: [bed] radius_mm: expected a length > 0, got a string");
  EXPECT_EQ(error_of("[bed]\nn_pebbles = 6.5\n"),
            "cfg.toml:2: [bed] n_pebbles: expected an integer in [1, 50000000], got a float");
  EXPECT_EQ(error_of("[bed]\nperiodic_x = 1\n"), "cfg.toml:2: [bed] periodic_x: expected true or false, got an integer");
  EXPECT_EQ(error_of("[bed]\nradius_distribution = \"gauss\"\n"),
            "cfg.toml:2: [bed] radius_distribution: expected one of \"constant\", \"gaussian\", got \"gauss\"");
  EXPECT_EQ(error_of("[modulus]\nfrom_fit = 3\n"), "cfg.toml:2: [modulus] from_fit: expected a string, got an integer");
  EXPECT_EQ(error_of("[contact]\nfriction = [0.2]\n"),
            "cfg.toml:2: [contact] friction: expected a number >= 0, got an array");
  EXPECT_EQ(error_of("[modulus]\nfrom_fit = \"a\\nb\"\n"),
            "cfg.toml:2: [modulus] from_fit: expected a path without control characters");
  EXPECT_EQ(error_of("[material]\npreset = \"steel\"\n"),
            "cfg.toml:2: [material] preset: expected one of \"li4sio4\", \"li2tio3\", \"custom\", got \"steel\"");
}

TEST(ConfigReader, NonFiniteAndOutOfRangeValuesAreErrors) {
  EXPECT_EQ(error_of("[bed]\nradius_mm = inf\n"), "cfg.toml:2: [bed] radius_mm: expected a finite number, got inf");
  EXPECT_EQ(error_of("[bed]\nradius_mm = nan\n"), "cfg.toml:2: [bed] radius_mm: expected a finite number, got nan");
  EXPECT_EQ(error_of("[load]\nmax_stress_GPa = 1e300\n"),
            "cfg.toml:2: [load] max_stress_GPa: expected a finite number, got 1e+300");
  EXPECT_EQ(error_of("[bed]\nradius_mm = -0.25\n"), "cfg.toml:2: [bed] radius_mm: expected a length > 0, got -0.25");
  EXPECT_EQ(error_of("[bed]\nradius_mm = 0\n"), "cfg.toml:2: [bed] radius_mm: expected a length > 0, got 0");
  EXPECT_EQ(error_of("[contact]\nfriction = -0.1\n"), "cfg.toml:2: [contact] friction: expected a number >= 0, got -0.1");
  EXPECT_EQ(error_of("[contact]\nrestitution = 0.05\n"),
            "cfg.toml:2: [contact] restitution: expected a number in (0.05, 1], got 0.05");
  EXPECT_EQ(error_of("[contact]\nrestitution = 1.01\n"),
            "cfg.toml:2: [contact] restitution: expected a number in (0.05, 1], got 1.01");
  EXPECT_EQ(parse("[contact]\nrestitution = 1\n").contact.restitution, 1.0);
  EXPECT_EQ(error_of("[pack]\ntarget_packing_fraction = 0.74\n"),
            "cfg.toml:2: [pack] target_packing_fraction: expected a number in (0, 0.74), got 0.74");
  EXPECT_EQ(error_of("[pack]\ntarget_packing_fraction = 0\n"),
            "cfg.toml:2: [pack] target_packing_fraction: expected a number in (0, 0.74), got 0");
  EXPECT_EQ(error_of("[bed]\nn_pebbles = 0\n"), "cfg.toml:2: [bed] n_pebbles: expected an integer in [1, 50000000], got 0");
  EXPECT_EQ(error_of("[bed]\nn_pebbles = 50000001\n"),
            "cfg.toml:2: [bed] n_pebbles: expected an integer in [1, 50000000], got 50000001");
  EXPECT_EQ(parse("[bed]\nn_pebbles = 50000000\n").bed.n_pebbles, 50'000'000u);
  EXPECT_EQ(error_of("[material]\npoisson_ratio = 0.5\n"),
            "cfg.toml:2: [material] poisson_ratio: expected a number in (-1, 0.5), got 0.5");
  EXPECT_EQ(error_of("[walls]\npoisson_ratio = -1\n"),
            "cfg.toml:2: [walls] poisson_ratio: expected a number in (-1, 0.5), got -1");
  EXPECT_EQ(error_of("[pack]\nseed = -1\n"), "cfg.toml:2: [pack] seed: expected an integer >= 0, got -1");
  EXPECT_EQ(error_of("[time]\nsafety_factor = 0\n"),
            "cfg.toml:2: [time] safety_factor: expected a number in (0, 1], got 0");
  EXPECT_EQ(error_of("[output]\nvtu_snapshots = 100001\n"),
            "cfg.toml:2: [output] vtu_snapshots: expected an integer in [0, 100000], got 100001");
}

TEST(ConfigReader, InconsistentValuesAreErrors) {
  EXPECT_EQ(error_of("[bed]\nradius_distribution = \"gaussian\"\nradius_mm = 0.3\nradius_sigma_mm = 0.1\n"),
            "cfg.toml:4: [bed] radius_sigma_mm: expected less than radius/3 = 0.09999999999999999 (the Gaussian is cut "
            "at 3 sigma and every radius must stay positive), got 0.1");
  EXPECT_EQ(error_of("[bed]\nradius_mm = 0.25\nhalf_width_y_mm = 0.2\n"),
            "cfg.toml:3: [bed] half_width_y_mm: expected more than the largest radius 0.25 (a pebble must fit), got 0.2");
  const std::string both = error_of("[modulus]\nweibull_scale_GPa = 50\nweibull_mean_GPa = 49\n");
  EXPECT_EQ(both, "cfg.toml:3: [modulus] weibull_mean_GPa: give the Weibull scale or the mean, not both "
                  "(weibull_scale_GPa is on line 2)");
  EXPECT_EQ(error_of("[modulus]\ndistribution = \"continuous\"\nweibull_mean_GPa = 0\n"),
            "cfg.toml:3: [modulus] a distributed modulus needs weibull_scale or weibull_mean > 0, or from_fit");
  EXPECT_EQ(error_of("[load]\nseating_stress_MPa = 7\n"),
            "cfg.toml:2: [load] seating_stress_MPa: expected less than max_stress / seating_confirm_factor 2 = 3, got 7");
  EXPECT_EQ(error_of("[load]\nmax_stress_kPa = 4\n"),
            "cfg.toml:2: [load] max_stress_kPa: expected more than seating_confirm_factor 2 x seating_stress = 10, got 4");
  // Seating is fixed at seating_confirm_factor x seating_stress: a top stress below it never seats.
  EXPECT_EQ(error_of("[load]\nmax_stress_kPa = 8\nseating_confirm_factor = 2\n"),
            "cfg.toml:3: [load] seating_confirm_factor: expected less than max_stress / seating_stress = 1.6, got 2");
  EXPECT_EQ(error_of("[load]\nmax_stress_kPa = 4\nseating_confirm_factor = 1\n"),
            "cfg.toml:2: [load] max_stress_kPa: expected more than seating_stress = 5, got 4");
  EXPECT_EQ(error_of("[load]\nmode = \"servo\"\nservo_stress_kPa = 8\n"),
            "cfg.toml:3: [load] servo_stress_kPa: expected more than seating_confirm_factor 2 x seating_stress = 10, got 8");
  EXPECT_DOUBLE_EQ(parse("[load]\nmax_stress_kPa = 8\nseating_confirm_factor = 1.5\n").load.seating_confirm_factor, 1.5);
  EXPECT_EQ(error_of("[load]\nmode = \"none\"\n"),
            "cfg.toml:2: [load] mode \"none\" needs duration_s > 0 (the simulated time)");
  EXPECT_DOUBLE_EQ(parse("[load]\nmode = \"none\"\nduration_ms = 3\n").load.duration_s, 3e-3);
}

TEST(ConfigReader, HugeInputIsRefusedBeforeParsing) {
  const std::string huge(io::kMaxConfigBytes + 1, '#');
  EXPECT_EQ(error_of(huge), "cfg.toml: config is 1048577 bytes, above the limit of 1048576");
  // A megabyte-long unknown key must not run the quadratic did-you-mean on it.
  const std::string long_key(100000, 'k');
  const std::string e = error_of("[bed]\n" + long_key + " = 1\n");
  EXPECT_EQ(e.rfind("cfg.toml:2: [bed] unknown key 'kkk", 0), 0u);
  EXPECT_LT(e.size(), 400u);
}

TEST(ConfigReader, ReadConfigNamesAMissingFile) {
  try {
    io::read_config("/nonexistent/bed.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/bed.toml: no such file");
  }
}

TEST(ConfigReader, DescribeParsesBackToTheSameConfiguration) {
  const RunConfig original = parse(R"(
[bed]
n_pebbles = 1234
radius_um = 333.3
radius_distribution = "gaussian"
radius_sigma_um = 11.1
half_width_x_mm = 7.77
half_width_y_mm = 3.1
periodic_x = true
[material]
preset = "li2tio3"
poisson_ratio = 0.21
[modulus]
distribution = "continuous"
E_GPa = 77.7
weibull_shape = 2.3
weibull_scale_GPa = 51.3
weibull_mean_GPa = 0
classes = 3
truncate_kappa = 0
from_fit = "dir with \"quotes\" and \\ back/summary.json"
[strength]
weibull_shape = 3.1
weibull_scale_uJ = 17.3
lab_energy_per_contact = "half"
draws = 17
during_loading = "remove"
softened_modulus_kPa = 2.2
[contact]
friction = 0.35
wall_friction = 0.15
restitution = 0.7
rolling_friction = 0.01
limit_force = true
[walls]
E_GPa = 210
poisson_ratio = 0.29
[pack]
method = "pour"
target_packing_fraction = 0.61
insertion_expansion = 3.3
compaction_time_ms = 1.7
kinetic_energy_per_pebble_J = 3e-13
max_relaxation_time_ms = 33
seed = 987654321
[load]
mode = "servo"
max_stress_MPa = 4.4
platen_velocity_mm_s = 7.1
seating_stress_kPa = 3.3
servo_stress_MPa = 2.2
servo_gain_m_s_Pa = 1.1e-9
hold_time_ms = 0.3
duration_ms = 0.1
[time]
timestep_us = 0.0123
safety_factor = 0.15
gravity_m_s2 = 1.62
skin_fraction = 0.3
[output]
stress_rows = 99
vtu_snapshots = 0
checkpoint_interval_s = 60
)");
  const std::string text = io::describe_config(original);
  const RunConfig again = io::parse_config(text, "cfg.toml");
  expect_same(original, again);
  EXPECT_EQ(io::describe_config(again), text);
  EXPECT_EQ(again.modulus.from_fit, "dir with \"quotes\" and \\ back/summary.json");
  EXPECT_NE(text.find("radius_m = 0.0003333"), std::string::npos) << text;
  // The test can fail: a changed value changes the description.
  RunConfig changed = again;
  changed.contact.friction = 0.36;
  EXPECT_NE(io::describe_config(changed), text);
}

TEST(ConfigReader, ShippedExampleIsThePaperBedA1) {
  const auto path = std::filesystem::path(PEBBLEDEM_SOURCE_DIR) / "examples" / "bed_a1.toml";
  const RunConfig example = io::read_config(path);
  RunConfig defaults;
  expect_same(example, defaults);
}

TEST(ConfigReader, DocsListEveryKey) {
  const auto docs = io::read_text_file(std::filesystem::path(PEBBLEDEM_SOURCE_DIR) / "docs" / "config.md");
  for (const auto& section : io::config_schema()) {
    const std::string heading = fmt::format("## [{}]", section.name);
    const auto at = docs.find(heading);
    ASSERT_NE(at, std::string::npos) << "docs/config.md lacks a heading for [" << section.name << "]";
    const auto end = docs.find("\n## ", at + 1);
    const std::string body = docs.substr(at, end == std::string::npos ? std::string::npos : end - at);
    for (const auto& key : section.keys)
      EXPECT_NE(body.find(fmt::format("`{}`", key.si_key())), std::string::npos)
          << "docs/config.md [" << section.name << "] lacks `" << key.si_key() << "`";
  }
}

}  // namespace io_config_reader_test
}  // namespace
