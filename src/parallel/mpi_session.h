#pragma once
// The process's MPI life: MPI is initialised only when a launcher started the process (mpirun,
// mpiexec, srun: seen in the environment), so the same binary runs serially, without touching MPI,
// when started on its own. Built without MPI (PEBBLEDEM_MPI off) every function gives a one-rank
// run's answer (rank 0 of 1, a barrier does nothing, a broadcast or gather returns its own value,
// abort_all exits), so callers need no #ifdef.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "common/exact_sum.h"
#include "parallel/communicator.h"

namespace pebbledem::parallel {

// Whether this build has MPI (the CMake option PEBBLEDEM_MPI).
bool built_with_mpi();
// Whether an MPI launcher started this process (OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMIX_RANK, ...).
bool launched_by_mpi();

// Initialises MPI (threads funnelled: OpenMP threads never call MPI) when launched by MPI, and
// finalises it at the end of scope. One per process, in main.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// Empty, or why this process cannot run as started: a launcher started several processes but
// this binary was built without MPI (each would run the whole job into the same folder).
std::string mpi_launch_problem();

// Rank and size in MPI_COMM_WORLD: 0 and 1 when MPI is not running.
int world_rank();
int world_size();
// Whether this is rank 0 (the rank that prints and writes the outputs).
inline bool is_root_rank() { return world_rank() == 0; }
// Waits for every rank (no-op without MPI).
void barrier();
// Every rank's value, in rank order, on every rank.
std::vector<double> all_gather(double value);
// Rank 0's value on every rank.
double broadcast_from_root(double value);
// The largest value over all ranks, on every rank.
double all_max(double value);
// Exact accumulators and counters summed elementwise over all ranks in place (the words of each
// ExactSum are added as integers: the result does not depend on the rank count or order).
void all_sum(std::span<ExactSum> sums, std::span<std::uint64_t> counts);
// all_sum, the largest `value` over all ranks (returned) and a swap with the neighbours along one
// axis, over `comm`, in one meeting where the ranks are threads (Communicator::sum_max_and_swap).
double all_sum_max_and_swap(Communicator& comm, std::span<ExactSum> sums, std::span<std::uint64_t> counts, double value,
                            const int neighbour[2], const std::vector<double> out[2], const std::size_t known_in[2],
                            Communicator::Receiver& receiver);
// Runs `action` on rank 0 only; an exception it throws is thrown on every rank (an InputError as
// an InputError, anything else as a std::runtime_error with the same message), so that all ranks
// stop together after an error that only rank 0 could see (a results folder that exists).
void on_root_then_share(const std::function<void()>& action);
// Ends every rank (after an error on one of them, so that the others do not wait forever).
[[noreturn]] void abort_all(int exit_code);

}  // namespace pebbledem::parallel
