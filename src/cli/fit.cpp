// `pebbledem fit DATA --material M --out DIR`: single-pebble crush tests to per-pebble kappa,
// strain energy and bed critical force, with Weibull statistics of the batch (paper sections
// 3.1-3.3). All checks and fits run before anything is written; outputs are written atomically.
#include <chrono>
#include <iostream>
#include <map>

#include <fmt/format.h>

#include "cli/command_registry.h"
#include "common/error.h"
#include "crushtest/batch_fit.h"
#include "crushtest/batch_statistics.h"
#include "crushtest/curve_reader.h"
#include "crushtest/fit_plots.h"
#include "crushtest/fit_report.h"
#include "io/atomic_file.h"

namespace pebbledem::cli {
namespace {
namespace fs = std::filesystem;
using namespace pebbledem::crushtest;

struct FitOptions {
  std::string data;
  std::string material = "";
  std::string out;
  bool force = false;
  std::string method = "least-squares";
  std::optional<double> E_bulk_GPa, nu, anvil_E_GPa, anvil_nu, force_limit_N;
  int classes = 10;
  bool exclude_flagged = false;
  bool strict = false;
  double min_r2 = AnalysisSettings{}.min_r2;
  std::vector<double> exponent_range{AnalysisSettings{}.min_exponent, AnalysisSettings{}.max_exponent};
  double max_seating = AnalysisSettings{}.max_seating_fraction;
  double drop_fraction = LandmarkOptions{}.drop_fraction;
  std::size_t min_points = LandmarkOptions{}.min_points;
  std::string energy_per_contact = "total";
  bool no_plots = false;
};

std::string material_names() {
  std::string names;
  for (const auto& m : physics::material_presets()) names += (names.empty() ? "" : ", ") + m.name;
  return names;
}

AnalysisSettings settings_from(const FitOptions& o) {
  AnalysisSettings s;
  const auto preset = physics::find_material(o.material);
  if (!preset) throw InputError("--material '" + o.material + "': unknown; presets are " + material_names());
  s.material = *preset;
  if (o.E_bulk_GPa) {
    if (!(*o.E_bulk_GPa > 0.0)) throw InputError("--E-bulk-GPa must be positive");
    s.material.E_bulk_Pa = *o.E_bulk_GPa * 1e9;
  }
  if (o.nu) {
    if (!(*o.nu >= 0.0 && *o.nu < 0.5)) throw InputError("--nu must be in [0, 0.5)");
    s.material.poisson_ratio = *o.nu;
  }
  if (o.anvil_E_GPa) {
    if (!(*o.anvil_E_GPa > 0.0)) throw InputError("--anvil-E-GPa must be positive");
    s.anvil.E_Pa = *o.anvil_E_GPa * 1e9;
  }
  if (o.anvil_nu) {
    if (!(*o.anvil_nu >= 0.0 && *o.anvil_nu < 0.5)) throw InputError("--anvil-nu must be in [0, 0.5)");
    s.anvil.poisson_ratio = *o.anvil_nu;
  }
  s.method = o.method == "scan" ? FitMethod::scan : FitMethod::least_squares;
  s.min_r2 = o.min_r2;
  if (o.exponent_range.size() != 2 || !(o.exponent_range[0] < o.exponent_range[1]))
    throw InputError("--exponent-range: expected LOW,HIGH with LOW < HIGH");
  s.min_exponent = o.exponent_range[0];
  s.max_exponent = o.exponent_range[1];
  s.max_seating_fraction = o.max_seating;
  s.force_limit_N = o.force_limit_N;
  s.landmarks.drop_fraction = o.drop_fraction;
  s.landmarks.min_points = o.min_points;
  s.energy_per_contact = o.energy_per_contact == "half" ? physics::LabEnergyPerContact::half : physics::LabEnergyPerContact::total;
  return s;
}

// Refuses a non-empty results folder before any work, without creating anything yet.
void check_output_dir(const fs::path& dir, bool force) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string() + ": exists and is not a folder");
  if (!fs::is_empty(dir, ec) && !force)
    throw InputError(dir.string() + ": results folder exists and is not empty; choose another --out or pass --force");
}

int run_fit(const FitOptions& options) {
  FitRun run;
  run.input = options.data;
  run.settings = settings_from(options);
  run.anvil_assumed = !options.anvil_E_GPa && !options.anvil_nu;
  run.exclude_flagged = options.exclude_flagged;
  run.classes = options.classes;
  check_output_dir(options.out, options.force);

  using Clock = std::chrono::steady_clock;
  auto stage_start = Clock::now();
  const auto lap = [&](const char* stage) {
    const auto now = Clock::now();
    run.timings_s.emplace_back(stage, std::chrono::duration<double>(now - stage_start).count());
    stage_start = now;
  };
  const CurveInput input = read_crush_input(options.data);
  lap("read");
  run.notes = input.notes;
  for (const auto& note : input.notes) std::cerr << "note: " << note << "\n";
  const BatchFit batch = fit_batch(input.pebbles, run.settings);
  lap("fit");
  for (const auto& skipped : batch.skipped) std::cerr << "warning: skipped: " << skipped.reason << "\n";
  if (batch.fitted.empty()) {
    if (batch.skipped.size() == 1) throw InputError(batch.skipped.front().reason);
    throw InputError(fmt::format("{}: no usable pebble among {} (first problem: {})", options.data, batch.read,
                                 batch.skipped.empty() ? "none found" : batch.skipped.front().reason));
  }
  if (options.strict && !batch.skipped.empty())
    throw InputError(fmt::format("{}: --strict: {} of {} pebbles unusable (first: {}); nothing written", options.data,
                                 batch.skipped.size(), batch.read, batch.skipped.front().reason));

  const BatchStatistics statistics = batch_statistics(batch.fitted, options.exclude_flagged, options.classes);
  lap("statistics");
  if (statistics.included.empty())
    std::cerr << "warning: every fitted pebble was left out of the statistics; the distributions are empty\n";

  const fs::path out = options.out;
  io::prepare_output_dir(out, options.force);
  io::write_file_atomically(out / "pebbles.csv", pebbles_csv(batch, statistics));
  std::vector<std::string> written{"pebbles.csv", "summary.json"};
  if (!options.no_plots) {
    std::vector<const CrushCurve*> curves;
    for (std::size_t index : batch.input_index) curves.push_back(&*input.pebbles[index].curve);
    for (auto& name : write_fit_plots(out, batch, statistics, curves)) written.push_back(name);
    lap("plots");
  }
  // Last, so that it can record how long the rest took.
  io::write_file_atomically(out / "summary.json", summary_json(batch, statistics, run).dump(2) + "\n");
  std::cout << console_summary(batch, statistics, run);
  std::string files;
  for (const auto& name : written) files += (files.empty() ? "" : ", ") + name;
  std::cout << "wrote " << (out / "").string() << ": " << files << "\n";
  return 0;
}

const CommandRegistration fit_registration{
    {"fit", 10,
     [](CLI::App& command) -> std::function<int()> {
       auto options = std::make_shared<FitOptions>();
       command.add_option("DATA", options->data,
                          "Crush tests: a CSV (pebble,diameter_mm,travel_mm,force_N; _um/_m units accepted), a Zwick .TXT export, "
                          "or a folder of either (one file per pebble)")
           ->required();
       command.add_option("--material", options->material, "Pebble material preset: " + material_names())->required();
       command.add_option("--out", options->out, "Results folder (refused if not empty, unless --force)")->required();
       command.add_flag("--force", options->force, "Write into a results folder that is not empty");
       command.add_option("--method", options->method,
                          "least-squares: Eq. 2 with a free contact offset (default); scan: the paper's kappa scan in (0, 1]")
           ->check(CLI::IsMember({"least-squares", "scan"}));
       command.add_option("--E-bulk-GPa", options->E_bulk_GPa, "Override the preset's bulk Young's modulus (kappa = 1)");
       command.add_option("--nu", options->nu, "Override the preset's Poisson ratio");
       command.add_option("--anvil-E-GPa", options->anvil_E_GPa, "Anvil Young's modulus (default 210, hardened steel)");
       command.add_option("--anvil-nu", options->anvil_nu, "Anvil Poisson ratio (default 0.30, hardened steel)");
       command.add_option("--classes", options->classes, "Equal-probability kappa classes for DEM beds")->capture_default_str()
           ->check(CLI::Range(1, 1000));
       command.add_flag("--exclude-flagged", options->exclude_flagged, "Leave flagged pebbles out of the batch statistics");
       command.add_flag("--strict", options->strict, "Fail (and write nothing) when any pebble is unusable");
       command.add_option("--min-r2", options->min_r2, "Flag poor_fit below this R^2")->capture_default_str();
       command.add_option("--exponent-range", options->exponent_range,
                          "Flag non_hertzian_exponent when the free exponent n of F ~ (s - s0)^n is outside LOW,HIGH (Hertz: 1.5)")
           ->delimiter(',')
           ->expected(2)
           ->capture_default_str();
       command.add_option("--max-seating", options->max_seating,
                          "Flag long_seating when the force takes more than this fraction of the loaded travel to reach a quarter of the crush force (Hertz: 0.40)")
           ->capture_default_str();
       command.add_option("--force-limit-N", options->force_limit_N,
                          "Flag force_limit for crush forces at or above this (load cell or machine limit: the pebble did not break)");
       command.add_option("--drop-fraction", options->drop_fraction, "A drop below this fraction of the running maximum ends the curve")
           ->capture_default_str()
           ->check(CLI::Range(0.01, 0.99));
       command.add_option("--min-points", options->min_points, "Fewest samples between the start of the load and the crush")
           ->capture_default_str()
           ->check(CLI::Range(std::size_t{5}, std::size_t{100000}));
       command.add_option("--energy-per-contact", options->energy_per_contact,
                          "Lab energy given to one bed contact in Eq. 7: total (the paper's) or half (two anvil contacts)")
           ->capture_default_str()
           ->check(CLI::IsMember({"total", "half"}));
       command.add_flag("--no-plots", options->no_plots, "Skip the PNG plots");
       return [options] { return run_fit(*options); };
     },
     "Fit Hertz's law to single-pebble crush tests: per-pebble kappa, strain energy, Weibull statistics"}};

}  // namespace
}  // namespace pebbledem::cli
