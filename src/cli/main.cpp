// pebbledem: one executable, one subcommand per src/cli/<name>.cpp.
#if __has_include(<malloc.h>)
#include <malloc.h>  // mallopt (glibc)
#endif

#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

#include "cli/command_registry.h"
#include "common/error.h"
#include "parallel/mpi_session.h"

namespace pebbledem::cli {
std::vector<CommandSpec>& command_registry() {
  static std::vector<CommandSpec> registry;
  return registry;
}
}  // namespace pebbledem::cli

namespace {
// Errors reach the user as one line whatever the message quotes from hostile input: control
// characters (a newline in a file name, a TOML string) become spaces, and the length is capped.
std::string one_line(const char* what) {
  std::string out;
  for (const char* c = what; *c && out.size() < 2000; ++c)
    out.push_back(static_cast<unsigned char>(*c) < 0x20 || *c == 0x7f ? ' ' : *c);
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace pebbledem;
#if defined(M_MMAP_THRESHOLD)
  // Allocations of 128 KiB and more (a bed's per-pebble arrays from 16,000 pebbles, its lists,
  // the list build's scratch) map their own pages and give them back when freed. glibc's default
  // raises that bound to the largest block freed so far, after which the build's scratch is cut
  // from the heap wherever it fits, and the peak memory of a run depends on the history of its
  // allocations: the 512,000-pebble benchmark peaked at 965 to 1,020 B a pebble from one build to
  // the next, and at 943 B in every build with the bound fixed at 1 MiB (docs/performance.md,
  // "Memory"). At 1 MiB a 64,000-pebble bed's 512 KB arrays still came from the heap, where the
  // holes that each list build's re-sort and each network check left grew to 9 MB by 5 MPa, some
  // 5 MB of it resident: 128 KiB took its run to 6 MPa from 1,064 to 948 B a pebble, the same
  // bytes out (docs/performance.md, "A run's memory, session 32").
  mallopt(M_MMAP_THRESHOLD, 128 << 10);
#endif
  // MPI only when mpirun (or srun) started the process: otherwise the same binary runs serially.
  parallel::MpiSession mpi(argc, argv);
  // Errors every rank meets together (a bad input, a guard of the simulation) are printed once;
  // any other error ends all ranks, so that none waits forever for a rank that has stopped.
  const bool quiet_rank = parallel::world_rank() != 0;
  CLI::App app{"pebbledem: DEM of ceramic breeder pebble beds with a per-pebble Young's modulus"};
  app.set_version_flag("--version", std::string("pebbledem ") + PEBBLEDEM_VERSION);
  app.require_subcommand(1);

  auto& registry = cli::command_registry();
  std::sort(registry.begin(), registry.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  std::map<CLI::App*, std::function<int()>> actions;
  for (auto& spec : registry) {
    CLI::App* command = app.add_subcommand(spec.name, spec.description);
    actions[command] = spec.setup(*command);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (const std::string problem = parallel::mpi_launch_problem(); !problem.empty()) throw InputError(problem);
    for (auto& [command, action] : actions)
      if (command->parsed()) return action();
  } catch (const InputError& e) {
    if (!quiet_rank) std::cerr << "error: " << one_line(e.what()) << "\n";
    return 2;
  } catch (const SimulationError& e) {
    if (!quiet_rank) std::cerr << "error: simulation stopped: " << one_line(e.what()) << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << (parallel::world_size() > 1 ? "error (rank " + std::to_string(parallel::world_rank()) + "): " : "error: ")
              << one_line(e.what()) << "\n";
    if (parallel::world_size() > 1) parallel::abort_all(1);
    return 1;
  }
  return 1;
}
