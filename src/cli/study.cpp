// `pebbledem study STUDY.toml --out DIR [--quick]`: the paper's parametric study end to end.
#include <omp.h>

#include <iostream>
#include <sstream>

#include <fmt/format.h>

#include "cli/command_registry.h"
#include "cli/split_study_bed.h"
#include "io/atomic_file.h"
#include "io/study_reader.h"
#include "io/study_report.h"
#include "io/table_reader.h"
#include "common/error.h"

namespace pebbledem::cli {
namespace {
struct StudyCommandOptions {
  std::string study_path, out_dir, beds;
  bool force = false, quiet = false, quick = false;
  std::size_t pebbles = 0, split_from = 4000;
  int threads = 0;
} study_command;

int run_study_command() {
  const auto study = io::read_study(study_command.study_path);  // every bed config validated before any run
  io::prepare_output_dir(study_command.out_dir, study_command.force);
  if (study_command.threads > 0) omp_set_num_threads(study_command.threads);
  omp_set_max_active_levels(1);  // beds in parallel, each bed on one thread
  scenario::StudyOptions options;
  options.quick = study_command.quick;
  options.pebbles_override = study_command.pebbles;
  options.quiet = study_command.quiet;
  // The last beds of an uneven round run split between thread ranks (2 cores: about 1.7x a bed on
  // one, where OpenMP threads on one bed gave 1.0-1.6x on this VM).
  options.run_split = split_study_bed_runner(study_command.quiet);
  options.wide_bed_pebbles = study_command.split_from;
  std::stringstream list(study_command.beds);
  for (std::string label; std::getline(list, label, ',');)
    if (!label.empty()) options.only_beds.push_back(label);
  for (const auto& label : options.only_beds) {
    bool found = false;
    for (const auto& b : study.beds) found = found || b.label == label;
    if (!found) throw InputError(study_command.study_path + ": --beds names '" + label + "', which the study does not have");
  }
  const double start = omp_get_wtime();
  const auto results = scenario::run_study(study, options, study_command.out_dir);
  const double wall = omp_get_wtime() - start;
  io::write_study_outputs(study_command.out_dir, study, options, results, wall);
  std::cout << io::read_text_file(std::filesystem::path(study_command.out_dir) / "table1.md");
  std::cout << fmt::format("{} beds in {:.0f} s; wrote {}/{{table1.csv,table1.md,fig4_stress_strain.png,"
                           "fig5_contact_force_pdf.png,report.md,summary.json}}\n", results.size(), wall, study_command.out_dir);
  return 0;
}

const CommandRegistration study_registration{
    {"study", 40,
     [](CLI::App& command) -> std::function<int()> {
       command.add_option("study", study_command.study_path, "Study file (TOML), e.g. examples/paper/study.toml")->required()->check(CLI::ExistingFile);
       command.add_option("--out", study_command.out_dir, "Results folder")->required();
       command.add_flag("--quick", study_command.quick, "Fewer pebbles per bed ([study] quick_pebbles), same physics");
       command.add_option("--pebbles", study_command.pebbles, "Pebbles per bed (overrides --quick), box narrowed to keep proportions")
           ->check(CLI::Range(50, 50'000'000));
       command.add_option("--beds", study_command.beds, "Comma-separated bed labels to run (default: all)");
       command.add_flag("--force", study_command.force, "Write into an existing, non-empty results folder");
       command.add_flag("--quiet,-q", study_command.quiet, "No progress on stderr");
       command.add_option("--threads", study_command.threads, "Threads (beds run in parallel, one per thread)")->check(CLI::Range(1, 1024));
       command.add_option("--split-from", study_command.split_from,
                          "Beds of at least this many pebbles take the spare threads of an uneven last round, split "
                          "between thread ranks (default 4000)")
           ->check(CLI::Range(std::size_t{1}, std::size_t{50'000'000}));
       return run_study_command;
     },
     "Run the paper's study: pack and compress every bed, Table 1, Fig. 4-5, report.md"}};
}  // namespace
}  // namespace pebbledem::cli
