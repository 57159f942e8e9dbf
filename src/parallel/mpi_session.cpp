#include "parallel/mpi_session.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "common/error.h"

#ifdef PEBBLEDEM_HAVE_MPI
#include <mpi.h>
#endif

namespace pebbledem::parallel {

bool launched_by_mpi() {
  // OpenMPI's mpirun, MPICH/Hydra and PMI-based launchers (srun) set one of these in each process.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(name)) return true;
  return false;
}

std::string mpi_launch_problem() {
  if (built_with_mpi()) return {};
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (!size) size = std::getenv("PMI_SIZE");
  if (size && std::atoi(size) > 1)
    return "started on several MPI ranks, but this pebbledem was built without MPI: rebuild with "
           "cmake -DPEBBLEDEM_MPI=ON (scripts/setup.sh does), or run it without mpirun";
  return {};
}

#ifdef PEBBLEDEM_HAVE_MPI

bool built_with_mpi() { return true; }

namespace {
bool initialised_here = false;
bool running() {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  return initialised && !finalised;
}
}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
  if (!launched_by_mpi() || running()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  initialised_here = true;
}

MpiSession::~MpiSession() {
  if (initialised_here && running()) MPI_Finalize();
}

int world_rank() {
  if (!running()) return 0;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

int world_size() {
  if (!running()) return 1;
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

void abort_all(int exit_code) {
  if (running()) MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::exit(exit_code);
}

void barrier() {
  if (running()) MPI_Barrier(MPI_COMM_WORLD);
}

double broadcast_from_root(double value) {
  if (running()) MPI_Bcast(&value, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  return value;
}

double all_max(double value) {
  if (world_size() > 1) MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return value;
}

void all_sum(std::span<ExactSum> sums, std::span<std::uint64_t> counts) {
  if (world_size() < 2) return;
  constexpr auto W = static_cast<std::size_t>(ExactSum::kWords);
  thread_local std::vector<std::int64_t> words;
  thread_local std::vector<double> overflow;
  words.resize(sums.size() * W + counts.size());
  overflow.resize(sums.size());
  for (std::size_t k = 0; k < sums.size(); ++k) {
    sums[k].to_words(std::span<std::int64_t, ExactSum::kWords>(words.data() + k * W, W));
    overflow[k] = sums[k].overflow();
  }
  for (std::size_t k = 0; k < counts.size(); ++k) words[sums.size() * W + k] = static_cast<std::int64_t>(counts[k]);
  MPI_Allreduce(MPI_IN_PLACE, words.data(), static_cast<int>(words.size()), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  // Terms out of the exact range (a run blowing up) are rare: their plain sums only when there are some.
  bool any_overflow = false;
  for (std::size_t k = 0; k < sums.size(); ++k) any_overflow = any_overflow || words[k * W + W - 1] != 0;
  if (any_overflow) MPI_Allreduce(MPI_IN_PLACE, overflow.data(), static_cast<int>(overflow.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  for (std::size_t k = 0; k < sums.size(); ++k)
    sums[k].from_words(std::span<const std::int64_t, ExactSum::kWords>(words.data() + k * W, W), overflow[k]);
  for (std::size_t k = 0; k < counts.size(); ++k) counts[k] = static_cast<std::uint64_t>(words[sums.size() * W + k]);
}

std::vector<double> all_gather(double value) {
  std::vector<double> all(static_cast<std::size_t>(world_size()), value);
  if (running()) MPI_Allgather(&value, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, MPI_COMM_WORLD);
  return all;
}

void on_root_then_share(const std::function<void()>& action) {
  int kind = 0;  // 0: done, 1: InputError, 2: another error
  std::string message;
  if (world_rank() == 0) {
    try {
      action();
    } catch (const InputError& e) {
      kind = 1, message = e.what();
    } catch (const std::exception& e) {
      kind = 2, message = e.what();
    }
  }
  if (running()) {
    int length = static_cast<int>(message.size());
    MPI_Bcast(&kind, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Bcast(&length, 1, MPI_INT, 0, MPI_COMM_WORLD);
    message.resize(static_cast<std::size_t>(length));
    MPI_Bcast(message.data(), length, MPI_CHAR, 0, MPI_COMM_WORLD);
  }
  if (kind == 1) throw InputError(message);
  if (kind == 2) throw std::runtime_error(message);
}

#else

bool built_with_mpi() { return false; }
MpiSession::MpiSession(int&, char**&) {}
MpiSession::~MpiSession() = default;
int world_rank() { return 0; }
int world_size() { return 1; }
void abort_all(int exit_code) { std::exit(exit_code); }
void barrier() {}
double broadcast_from_root(double value) { return value; }
std::vector<double> all_gather(double value) { return {value}; }
double all_max(double value) { return value; }
void all_sum(std::span<ExactSum>, std::span<std::uint64_t>) {}
void on_root_then_share(const std::function<void()>& action) { action(); }

#endif

}  // namespace pebbledem::parallel
