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
std::string study_path, out_dir, beds;
bool force = false, quiet = false, quick = false;
std::size_t pebbles = 0, split_from = 4000;
int threads = 0;

int run_study_command() {
  const auto study = io::read_study(study_path);  // every bed config validated before any run
  io::prepare_output_dir(out_dir, force);
  if (threads > 0) omp_set_num_threads(threads);
  omp_set_max_active_levels(1);  // beds in parallel, each bed on one thread
  scenario::StudyOptions options;
  options.quick = quick;
  options.pebbles_override = pebbles;
  options.quiet = quiet;
  // The last beds of an uneven round run split between thread ranks (2 cores: about 1.7x a bed on
  // one, where OpenMP threads on one bed gave 1.0-1.6x on this VM).
  options.run_split = split_study_bed_runner(quiet);
  options.wide_bed_pebbles = split_from;
  std::stringstream list(beds);
  for (std::string label; std::getline(list, label, ',');)
    if (!label.empty()) options.only_beds.push_back(label);
  for (const auto& label : options.only_beds) {
    bool found = false;
    for (const auto& b : study.beds) found = found || b.label == label;
    if (!found) throw InputError(study_path + ": --beds names '" + label + "', which the study does not have");
  }
  const double start = omp_get_wtime();
  const auto results = scenario::run_study(study, options, out_dir);
  const double wall = omp_get_wtime() - start;
  io::write_study_outputs(out_dir, study, options, results, wall);
  std::cout << io::read_text_file(std::filesystem::path(out_dir) / "table1.md");
  std::cout << fmt::format("{} beds in {:.0f} s; wrote {}/{{table1.csv,table1.md,fig4_stress_strain.png,"
                           "fig5_contact_force_pdf.png,report.md,summary.json}}\n", results.size(), wall, out_dir);
  return 0;
}

const CommandRegistration study_registration{
    {"study", 40,
     [](CLI::App& command) -> std::function<int()> {
       command.add_option("study", study_path, "Study file (TOML), e.g. examples/paper/study.toml")->required()->check(CLI::ExistingFile);
       command.add_option("--out", out_dir, "Results folder")->required();
       command.add_flag("--quick", quick, "Fewer pebbles per bed ([study] quick_pebbles), same physics");
       command.add_option("--pebbles", pebbles, "Pebbles per bed (overrides --quick), box narrowed to keep proportions")
           ->check(CLI::Range(50, 50'000'000));
       command.add_option("--beds", beds, "Comma-separated bed labels to run (default: all)");
       command.add_flag("--force", force, "Write into an existing, non-empty results folder");
       command.add_flag("--quiet,-q", quiet, "No progress on stderr");
       command.add_option("--threads", threads, "Threads (beds run in parallel, one per thread)")->check(CLI::Range(1, 1024));
       command.add_option("--split-from", split_from,
                          "Beds of at least this many pebbles take the spare threads of an uneven last round, split "
                          "between thread ranks (default 4000)")
           ->check(CLI::Range(std::size_t{1}, std::size_t{50'000'000}));
       return run_study_command;
     },
     "Run the paper's study: pack and compress every bed, Table 1, Fig. 4-5, report.md"}};
}  // namespace
}  // namespace pebbledem::cli
