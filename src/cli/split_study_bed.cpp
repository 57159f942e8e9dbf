#include "cli/split_study_bed.h"

#include <omp.h>

#include <memory>

#include "cli/parallel_run.h"
#include "io/compression_outputs.h"
#include "parallel/communicator.h"
#include "parallel/halo_exchange.h"
#include "parallel/mpi_session.h"
#include "parallel/parallel_outputs.h"
#include "parallel/state_transfer.h"

namespace pebbledem::cli {
scenario::SplitBedRunner split_study_bed_runner(bool quiet) {
  return [quiet](const scenario::RunConfig& config, dem::ParticleStore particles, const std::filesystem::path& folder,
                 const std::string& progress_label, nlohmann::json summary, int ranks) {
    scenario::StudyBedCycle cycle;
    parallel::run_as_thread_ranks(ranks, [&] {
      omp_set_num_threads(1);
      const bool root = parallel::is_root_rank();
      // Every rank starts from the whole bed, as the serial run does, and keeps its own part.
      // The first forces are then evaluated again on the split bed from released springs, as the
      // serial run's were from the packing's (parallel_fresh_run does the same): the contacts'
      // forces that the first stress row sums exist on every rank, and the bits are the serial
      // run's from there on.
      auto setup = scenario::make_compression(config, particles);
      const auto exchange = split_whole_bed(setup.simulation, config.parallel);
      setup.simulation.reset_springs();
      setup.simulation.recompute_forces();
      std::unique_ptr<io::CompressionFiles> files;
      if (root) files = std::make_unique<io::CompressionFiles>(folder, config.output.vtu_snapshots > 0);
      // The run's files as ParallelCompressionFiles writes them; the contacts at peak gathered on
      // rank 0 in the serial run's order, for the study's tables and crush prediction.
      parallel::ParallelCompressionFiles split_files(folder, config.output.vtu_snapshots > 0, files.get());
      scenario::StudyBedObserver observer(split_files, [](const dem::Simulation& sim) {
        return parallel::gather_contacts(analysis::touching_contacts(sim));
      });
      scenario::ProgressReporter progress(progress_label, quiet || !root, 5.0);
      const auto result = scenario::run_compression(setup, config, observer, progress);
      split_files.commit_snapshot();
      dem::SimulationState local;
      setup.simulation.save_state(local);
      dem::SimulationState whole = parallel::gather_state(local);
      if (root) {
        const dem::Simulation gathered(std::move(whole));
        files->finish(gathered, result, summary);
        cycle.result = result;
        cycle.curve = std::move(observer.curve);
        cycle.contacts = std::move(observer.contacts);
      }
      return 0;
    });
    return cycle;
  };
}

}  // namespace pebbledem::cli
