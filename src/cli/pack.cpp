// `pebbledem pack CONFIG --out DIR`: pack the configured bed and write packing.csv.
#include <iostream>

#include <fmt/format.h>

#include "cli/command_registry.h"
#include "cli/parallel_run.h"
#include "cli/run_support.h"
#include "io/atomic_file.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "io/vtu_writer.h"
#include "parallel/mpi_session.h"
#include "scenario/packing.h"

namespace pebbledem::cli {
namespace {

nlohmann::json packing_summary(const scenario::PackResult& p) {
  nlohmann::json j;
  j["pebbles"] = p.particles.size();
  j["bed_height_m"] = p.bed_height_m;
  j["packing_fraction_total"] = p.packing_fraction_total;
  j["packing_fraction_bulk"] = p.packing_fraction_bulk;
  j["compaction_lid_height_m"] = p.lid_height_m;
  j["settled"] = p.settled;
  j["final_kinetic_energy_J"] = p.final_kinetic_energy_J;
  j["steps"] = p.steps;
  j["simulated_time_s"] = p.simulated_time_s;
  j["timestep_s"] = p.timestep_s;
  j["timestep"] = p.timestep_description;
  j["wall_time_s"] = p.wall_time_s;
  j["steps_by_phase"] = {{"compaction", p.compaction_steps}, {"relaxation_under_lid", p.lid_relaxation_steps},
                         {"settling", p.settling_steps}};
  j["neighbor_rebuilds"] = p.rebuilds;
  j["engine_time_s"] = {{"neighbor_search", p.phase_times.neighbor_s}, {"forces", p.phase_times.forces_s},
                        {"integration", p.phase_times.integration_s}};
  j["particle_steps_per_s"] = p.wall_time_s > 0 ? static_cast<double>(p.steps) * static_cast<double>(p.particles.size()) / p.wall_time_s : 0.0;
  j["moduli"] = p.moduli.description;
  j["moduli_truncated_mass"] = p.moduli.truncated_mass;
  j["moduli_realised_mean_Pa"] = p.moduli.realised_mean_Pa;
  j["moduli_class_values_Pa"] = p.moduli.class_values_Pa;
  return j;
}

}  // namespace

std::string describe_packing(const scenario::PackResult& p) {
  return fmt::format("{} pebbles packed: bed height {:.4g} mm, packing fraction {:.4f} (bulk {:.4f}), {} steps, {:.1f} s{}",
                     p.particles.size(), p.bed_height_m * 1e3, p.packing_fraction_total, p.packing_fraction_bulk, p.steps,
                     p.wall_time_s, p.settled ? "" : " (WARNING: kinetic energy did not fall below the threshold)");
}

void write_packing_outputs(const std::filesystem::path& dir, const scenario::PackResult& p, nlohmann::json summary) {
  io::write_packing_csv(dir / "packing.csv", p.particles);
  std::vector<double> E(p.particles.youngs_modulus.begin(), p.particles.youngs_modulus.end());
  io::write_particles_vtu(dir / "packing.vtu", p.particles, {{"youngs_modulus_Pa", E}});
  summary["packing"] = packing_summary(p);
  io::write_file_atomically(dir / "packing_summary.json", summary.dump(2) + "\n");
}

namespace {
CommonRunOptions options;

const CommandRegistration registration{
    {"pack", 20,
     [](CLI::App& command) -> std::function<int()> {
       add_common_run_options(command, options);
       return [] {
         const auto config = io::read_config(options.config_path);
         // Under mpirun every rank packs its sub-domain; rank 0 writes the outputs.
         const bool split = parallel::world_size() > 1, root = parallel::world_rank() == 0;
         parallel::on_root_then_share([&] { io::prepare_output_dir(options.out_dir, options.force); });
         const int threads = apply_threads(options);
         scenario::ProgressReporter progress("pack", options.quiet || !root);
         const scenario::PackSplit split_packing = split ? pack_split(config) : scenario::PackSplit{};
         const auto packed = scenario::pack_bed(config, progress, split ? &split_packing : nullptr);
         if (!root) return packed.settled ? 0 : 4;
         auto summary = provenance(config, threads);
         if (split) summary["mpi_ranks"] = parallel::world_size(), summary["decomposition"] = *split_packing.description;
         write_packing_outputs(options.out_dir, packed, summary);
         std::cout << packed.timestep_description << "\n" << packed.moduli.description << "\n" << describe_packing(packed) << "\n"
                   << "wrote " << options.out_dir << "/packing.csv\n";
         return packed.settled ? 0 : 4;
       };
     },
     "Pack a pebble bed (compaction or pouring) and write packing.csv; under mpirun split between the ranks"}};
}  // namespace

}  // namespace pebbledem::cli
