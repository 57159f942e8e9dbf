#pragma once
// The messages of a decomposed run, whoever carries them. A split bed's ranks are either MPI
// processes (mpirun: MpiCommunicator over MPI_COMM_WORLD) or threads of this one process
// (`--ranks N`: a ThreadTeam, run_as_thread_ranks). Both run the same decomposition, halo and
// reductions (parallel/halo_exchange.h), so they give the same bits as each other and as a serial
// run; the threads need no MPI build and no launcher, and unlike OpenMP threads sharing one bed's
// arrays, each writes only its own sub-domain's (docs/performance.md, "Thread ranks").
//
// Every operation is collective: all ranks call it, in the same order. Results that combine
// ranks' values combine them in rank order, the same on every rank.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

namespace pebbledem::parallel {

class Communicator {
 public:
  enum class Op { sum, max, min };

  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // A communicator of the same ranks whose messages cannot mix with this one's (MPI_Comm_dup).
  virtual std::unique_ptr<Communicator> duplicate() const = 0;

  virtual void barrier() = 0;
  // Elementwise over all ranks, in place; every rank gets the result.
  virtual void all_reduce(std::span<double> values, Op op) = 0;
  virtual void all_reduce(std::span<std::int64_t> values, Op op) = 0;
  // The largest value over all ranks, split so that other messages can go between (one at a time).
  virtual void begin_max(double value) = 0;
  virtual double end_max() = 0;
  // Every rank's value, in rank order.
  virtual std::vector<double> all_gather(double value) = 0;
  // Root's bytes on every rank (`bytes` is resized on the others).
  virtual void broadcast(std::vector<char>& bytes, int root) = 0;
  // Every rank's bytes, concatenated in rank order, on root; empty elsewhere.
  virtual std::vector<char> gather(std::span<const char> local, int root) = 0;
  // send[r] goes to rank r; recv[r] is what rank r sent here (both have size() entries).
  virtual void all_to_all(const std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& recv) = 0;
  // Along one axis of the grid: out[d] goes to neighbour[d] and in[d] comes from it, d = 0 (low)
  // and 1 (high); neighbour -1 is none (nothing sent or received). Every rank of the grid calls it
  // for the same axes in the same order. `known_in`, when given, is the sizes expected (a refresh).
  virtual void swap_with_neighbours(const int neighbour[2], const std::vector<double> out[2], std::vector<double> in[2],
                                    const std::size_t* known_in = nullptr) = 0;

  // Where sum_max_and_swap hands what arrives from each side. Called on the calling rank, once a
  // side, and never throws: a rank that stops between the meetings' barriers would free the
  // buffers that its neighbour still reads.
  struct Receiver {
    virtual void receive(int side, std::span<const double> values) noexcept = 0;

   protected:
    ~Receiver() = default;
  };
  // The end of a step, in one meeting of the ranks where the ranks share memory: `words` summed
  // elementwise over all ranks in place (integers: the same total in any order), the largest
  // `value` over all ranks (returned), and swap_with_neighbours, whose arrivals go to `receiver`.
  // What the three calls cost apart is three meetings, two barriers each, every one of them
  // waiting out the slower rank (docs/performance.md, "Thread ranks"). This default makes the
  // three calls (MPI).
  virtual double sum_max_and_swap(std::span<std::int64_t> words, double value, const int neighbour[2],
                                  const std::vector<double> out[2], const std::size_t known_in[2], Receiver& receiver);
};

// The calling thread's communicator: its team's while it runs as a thread rank, else
// MPI_COMM_WORLD's while MPI runs, else a one-rank communicator.
Communicator& world();

// Thrown in a thread rank that waits on its team after another rank has failed.
struct TeamAborted : std::runtime_error {
  TeamAborted() : std::runtime_error("another thread rank stopped with an error") {}
};

// Runs `body` on `ranks` threads of this process at once, each as one rank of a decomposed run
// (world() is its rank's communicator). Returns rank 0's result. If a rank throws, the others
// stop at their next collective call and the lowest rank's exception is rethrown here.
int run_as_thread_ranks(int ranks, const std::function<int()>& body);

// Whether the calling thread runs as a thread rank (run_as_thread_ranks).
bool in_thread_ranks();

}  // namespace pebbledem::parallel
