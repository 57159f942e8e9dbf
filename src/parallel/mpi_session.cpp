#include "parallel/mpi_session.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common/error.h"
#include "parallel/communicator.h"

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

// The collectives below go through the calling thread's communicator (parallel/communicator.h):
// MPI ranks, thread ranks and a single rank alike.
int world_rank() { return world().rank(); }
int world_size() { return world().size(); }
void barrier() { world().barrier(); }

double broadcast_from_root(double value) {
  std::vector<char> bytes(sizeof value);
  std::memcpy(bytes.data(), &value, sizeof value);
  world().broadcast(bytes, 0);
  std::memcpy(&value, bytes.data(), sizeof value);
  return value;
}

double all_max(double value) {
  world().all_reduce(std::span<double>(&value, 1), Communicator::Op::max);
  return value;
}

namespace {

// all_sum over `comm`, whose words (each accumulator's digits and count of overflow terms, then
// the counters) are summed by `sum_words`, a collective that may carry other messages too.
template <class SumWords>
void sum_exactly(Communicator& comm, std::span<ExactSum> sums, std::span<std::uint64_t> counts, SumWords sum_words) {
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
  sum_words(std::span<std::int64_t>(words));
  // Terms out of the exact range (a run blowing up) are rare: their plain sums only when there are some.
  bool any_overflow = false;
  for (std::size_t k = 0; k < sums.size(); ++k) any_overflow = any_overflow || words[k * W + W - 1] != 0;
  if (any_overflow) comm.all_reduce(std::span<double>(overflow), Communicator::Op::sum);
  for (std::size_t k = 0; k < sums.size(); ++k)
    sums[k].from_words(std::span<const std::int64_t, ExactSum::kWords>(words.data() + k * W, W), overflow[k]);
  for (std::size_t k = 0; k < counts.size(); ++k) counts[k] = static_cast<std::uint64_t>(words[sums.size() * W + k]);
}

}  // namespace

void all_sum(std::span<ExactSum> sums, std::span<std::uint64_t> counts) {
  Communicator& comm = world();
  if (comm.size() < 2) return;
  sum_exactly(comm, sums, counts, [&](std::span<std::int64_t> words) { comm.all_reduce(words, Communicator::Op::sum); });
}

double all_sum_max_and_swap(Communicator& comm, std::span<ExactSum> sums, std::span<std::uint64_t> counts, double value,
                            const int neighbour[2], const std::vector<double> out[2], const std::size_t known_in[2],
                            Communicator::Receiver& receiver) {
  double largest = value;
  sum_exactly(comm, sums, counts, [&](std::span<std::int64_t> words) {
    largest = comm.sum_max_and_swap(words, value, neighbour, out, known_in, receiver);
  });
  return largest;
}

std::vector<double> all_gather(double value) { return world().all_gather(value); }

void on_root_then_share(const std::function<void()>& action) {
  char kind = 0;  // 0: done, 1: InputError, 2: another error
  std::string message;
  Communicator& comm = world();
  if (comm.rank() == 0) {
    try {
      action();
    } catch (const InputError& e) {
      kind = 1, message = e.what();
    } catch (const std::exception& e) {
      kind = 2, message = e.what();
    }
  }
  if (comm.size() > 1) {
    std::vector<char> bytes(message.size() + 1);
    bytes[0] = kind;
    std::copy(message.begin(), message.end(), bytes.begin() + 1);
    comm.broadcast(bytes, 0);
    kind = bytes[0], message.assign(bytes.begin() + 1, bytes.end());
  }
  if (kind == 1) throw InputError(message);
  if (kind == 2) throw std::runtime_error(message);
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

void abort_all(int exit_code) {
  if (running()) MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::exit(exit_code);
}

#else

bool built_with_mpi() { return false; }
MpiSession::MpiSession(int&, char**&) {}
MpiSession::~MpiSession() = default;
void abort_all(int exit_code) { std::exit(exit_code); }

#endif

}  // namespace pebbledem::parallel
