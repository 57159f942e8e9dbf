// `pebbledem run CONFIG [--packing FILE] --out DIR`: oedometric compression of a bed (packed first
// when no packing is given), or any small scene from a packing file with `[load] mode = "none"`.
#include <iostream>

#include <fmt/format.h>

#include "cli/command_registry.h"
#include "cli/run_support.h"
#include "io/atomic_file.h"
#include "io/compression_outputs.h"
#include "io/config_reader.h"
#include "scenario/compression.h"
#include "scenario/packing.h"

namespace pebbledem::cli {

std::string describe_packing(const scenario::PackResult& p);
void write_packing_outputs(const std::filesystem::path& dir, const scenario::PackResult& p, nlohmann::json summary);

namespace {
CommonRunOptions options;
std::string packing_path;

int run_command() {
  const auto config = io::read_config(options.config_path);
  io::prepare_output_dir(options.out_dir, options.force);
  const int threads = apply_threads(options);
  nlohmann::json summary = provenance(config, threads);
  dem::ParticleStore particles;
  if (!packing_path.empty()) {
    particles = load_packing(packing_path, config);
    summary["packing_file"] = packing_path;
  } else {
    scenario::ProgressReporter pack_progress("pack", options.quiet);
    auto packed = scenario::pack_bed(config, pack_progress);
    std::cout << describe_packing(packed) << "\n";
    write_packing_outputs(options.out_dir, packed, summary);
    summary["packing_fraction_bulk"] = packed.packing_fraction_bulk;
    summary["packing_wall_time_s"] = packed.wall_time_s;
    particles = std::move(packed.particles);
  }
  auto setup = scenario::make_compression(config, std::move(particles));
  std::cout << setup.timestep_description << "\n";
  summary["timestep_s"] = setup.simulation.settings().timestep_s;
  summary["timestep"] = setup.timestep_description;
  summary["pebbles"] = setup.simulation.particles().size();
  io::CompressionFiles files(options.out_dir, config.output.vtu_snapshots > 0);
  scenario::ProgressReporter progress("run", options.quiet);
  const auto result = scenario::run_compression(setup, config, files, progress);
  double height = 0, total = 0, bulk = 0;
  scenario::measure_packing(setup.simulation.particles(), setup.frame.area_m2, height, total, bulk);
  summary["final_packing_fraction_bulk"] = bulk;
  files.finish(setup.simulation, result, summary);
  progress.finish(fmt::format("{} steps, {:.3g} particle-steps/s", result.steps, result.particle_steps_per_s));

  std::cout << fmt::format("bed height at seating {:.4g} mm (first contact {:.4g} mm)\n", result.bed_height_at_seating_m * 1e3,
                           result.bed_height_at_contact_m * 1e3);
  if (config.load.mode == scenario::LoadMode::cycle) {
    std::cout << fmt::format("strain at {:.3g} MPa: {:.3f} % (from first contact {:.3f} %), residual strain {:.3f} %\n",
                             result.peak_stress_Pa / 1e6, 100 * result.strain_at_peak, 100 * result.strain_at_peak_from_contact,
                             100 * result.residual_strain);
    std::cout << fmt::format("max contact force at peak {:.3g} N\n", result.max_contact_force_N);
  }
  std::cout << fmt::format("inertial number (max on loading above seating) {:.2e}: {}\n", result.max_inertial_number,
                           result.max_inertial_number < 1e-3 ? "quasi-static" : "NOT quasi-static (I >= 1e-3): lower the platen speed");
  std::cout << fmt::format("{} steps in {:.1f} s: {:.3g} particle-steps/s on {} threads\n", result.steps, result.wall_time_s,
                           result.particle_steps_per_s, threads);
  std::cout << "wrote " << options.out_dir << "/{stress_strain.csv,contacts_at_peak.csv,summary.json,particles.csv,...}\n";
  return config.load.mode == scenario::LoadMode::cycle && !(result.reached_peak && result.unloaded) ? 4 : 0;
}

const CommandRegistration registration{
    {"run", 30,
     [](CLI::App& command) -> std::function<int()> {
       add_common_run_options(command, options);
       command.add_option("--packing", packing_path,
                          "Packing CSV (id,x_m,y_m,z_m,r_m[,material and velocity columns]); packs the bed when absent")
           ->check(CLI::ExistingFile);
       return run_command;
     },
     "Compress a bed in an oedometer (or run a scene) and write stress-strain, contacts and snapshots"}};
}  // namespace

}  // namespace pebbledem::cli
