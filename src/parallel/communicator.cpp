// The one-rank communicator and the thread ranks' (parallel/communicator.h); MPI's is in
// communicator_mpi.cpp.
#include "parallel/communicator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <string>
#include <thread>

namespace pebbledem::parallel {

// MPI_COMM_WORLD's communicator while MPI runs, else null (communicator_mpi.cpp).
Communicator* mpi_world();

double Communicator::sum_max_and_swap(std::span<std::int64_t> words, double value, const int neighbour[2],
                                      const std::vector<double> out[2], const std::size_t known_in[2], Receiver& receiver) {
  all_reduce(words, Op::sum);
  all_reduce(std::span<double>(&value, 1), Op::max);
  thread_local std::vector<double> in[2];  // reused: this runs every step
  swap_with_neighbours(neighbour, out, in, known_in);
  for (int d = 0; d < 2; ++d)
    if (neighbour[d] >= 0) receiver.receive(d, in[d]);
  return value;
}

namespace {

template <class T>
T combine(T a, T b, Communicator::Op op) {
  switch (op) {
    case Communicator::Op::sum: return a + b;
    case Communicator::Op::max: return std::max(a, b);
    case Communicator::Op::min: return std::min(a, b);
  }
  return a;
}

class SerialCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::unique_ptr<Communicator> duplicate() const override { return std::make_unique<SerialCommunicator>(); }
  void barrier() override {}
  void all_reduce(std::span<double>, Op) override {}
  void all_reduce(std::span<std::int64_t>, Op) override {}
  void begin_max(double value) override { pending_ = value; }
  double end_max() override { return pending_; }
  std::vector<double> all_gather(double value) override { return {value}; }
  void broadcast(std::vector<char>&, int) override {}
  std::vector<char> gather(std::span<const char> local, int) override { return {local.begin(), local.end()}; }
  void all_to_all(const std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& recv) override { recv = send; }
  void swap_with_neighbours(const int neighbour[2], const std::vector<double> out[2], std::vector<double> in[2],
                            const std::size_t*) override {
    // A one-rank grid has no neighbours; a neighbour that is this rank gets its own message back.
    for (int d = 0; d < 2; ++d) in[d] = neighbour[d] == 0 ? out[1 - d] : std::vector<double>{};
  }

 private:
  double pending_ = 0;
};

// What the thread ranks of one run share: a barrier, one posted pointer per rank (each collective
// posts, meets at the barrier, reads what the others posted, and meets again before anyone may
// post the next), the split maximum's values, and the abort flag.
class ThreadTeam {
 public:
  explicit ThreadTeam(int ranks)
      : ranks_(ranks),
        spin_limit_(static_cast<unsigned>(ranks) <= std::max(1u, std::thread::hardware_concurrency()) ? 16384 : 256),
        posted_(static_cast<std::size_t>(ranks)),
        pending_(static_cast<std::size_t>(ranks)) {}
  int size() const { return ranks_; }

  // Spins, then sleeps until the last rank arrives (a futex, through std::atomic::wait). With a
  // core for every rank the spin lasts up to about 0.3 ms (16,384 pauses of 20 ns here): the ranks
  // of a step meet within tens of microseconds, and a sleeping rank takes about as long again to
  // wake (sleeping after 20 us cost 2 ranks 6 % of bed A.1's rate). With more ranks than cores a
  // spinning rank holds a core that the rank it waits for needs, so it spins 5 us only.
  void barrier() {
    if (aborted_.load(std::memory_order_relaxed)) throw TeamAborted();
    const std::uint64_t generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == ranks_) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_acq_rel);
      generation_.notify_all();
      return;
    }
    for (int spin = 0; spin < spin_limit_ && generation_.load(std::memory_order_acquire) == generation; ++spin) {
#if defined(__x86_64__)
      __builtin_ia32_pause();
#endif
    }
    while (generation_.load(std::memory_order_acquire) == generation) generation_.wait(generation, std::memory_order_acquire);
    if (aborted_.load(std::memory_order_relaxed)) throw TeamAborted();
  }
  // Wakes every rank waiting at the barrier; each then throws TeamAborted, as does any rank that
  // reaches a barrier later.
  void abort() {
    aborted_.store(true, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_acq_rel);
    generation_.notify_all();
  }
  const void*& posted(int rank) { return posted_[static_cast<std::size_t>(rank)]; }
  double& pending(int rank) { return pending_[static_cast<std::size_t>(rank)]; }

 private:
  const int ranks_;
  const int spin_limit_;
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint64_t> generation_{0};
  alignas(64) std::atomic<bool> aborted_{false};
  std::vector<const void*> posted_;
  std::vector<double> pending_;
};

class ThreadCommunicator final : public Communicator {
 public:
  ThreadCommunicator(ThreadTeam& team, int rank) : team_(team), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return team_.size(); }
  // Every call is collective and comes in the same order on every rank, so a duplicate can share
  // the team: its messages cannot overtake another communicator's.
  std::unique_ptr<Communicator> duplicate() const override { return std::make_unique<ThreadCommunicator>(team_, rank_); }
  void barrier() override { team_.barrier(); }
  void all_reduce(std::span<double> values, Op op) override { reduce(values, op); }
  void all_reduce(std::span<std::int64_t> values, Op op) override { reduce(values, op); }
  void begin_max(double value) override { team_.pending(rank_) = value; }
  double end_max() override {
    team_.barrier();
    double m = team_.pending(0);
    for (int r = 1; r < size(); ++r) m = std::max(m, team_.pending(r));
    team_.barrier();
    return m;
  }
  std::vector<double> all_gather(double value) override {
    team_.posted(rank_) = &value;
    team_.barrier();
    std::vector<double> all(static_cast<std::size_t>(size()));
    for (int r = 0; r < size(); ++r) all[static_cast<std::size_t>(r)] = *static_cast<const double*>(team_.posted(r));
    team_.barrier();
    return all;
  }
  void broadcast(std::vector<char>& bytes, int root) override {
    team_.posted(rank_) = &bytes;
    team_.barrier();
    std::vector<char> copy;
    if (rank_ != root) copy = *static_cast<const std::vector<char>*>(team_.posted(root));
    team_.barrier();
    if (rank_ != root) bytes = std::move(copy);
  }
  std::vector<char> gather(std::span<const char> local, int root) override {
    team_.posted(rank_) = &local;
    team_.barrier();
    std::vector<char> all;
    if (rank_ == root)
      for (int r = 0; r < size(); ++r) {
        const auto* part = static_cast<const std::span<const char>*>(team_.posted(r));
        all.insert(all.end(), part->begin(), part->end());
      }
    team_.barrier();
    return all;
  }
  void all_to_all(const std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& recv) override {
    team_.posted(rank_) = &send;
    team_.barrier();
    recv.resize(static_cast<std::size_t>(size()));
    for (int r = 0; r < size(); ++r)
      recv[static_cast<std::size_t>(r)] = (*static_cast<const std::vector<std::vector<double>>*>(team_.posted(r)))[static_cast<std::size_t>(rank_)];
    team_.barrier();
  }
  void swap_with_neighbours(const int neighbour[2], const std::vector<double> out[2], std::vector<double> in[2],
                            const std::size_t*) override {
    team_.posted(rank_) = out;
    team_.barrier();
    // What arrives from the low neighbour is what it sent towards its high side, and the reverse.
    for (int d = 0; d < 2; ++d) {
      if (neighbour[d] < 0) {
        in[d].clear();
        continue;
      }
      const auto* theirs = static_cast<const std::vector<double>*>(team_.posted(neighbour[d]));
      in[d].assign(theirs[1 - d].begin(), theirs[1 - d].end());
    }
    team_.barrier();
  }
  // One barrier pair for all three: each rank posts its words, its value and its messages, then
  // reads the others' in place (the words summed in rank order into a buffer kept between calls,
  // the messages handed to the receiver straight from the neighbour's buffer, no copy between).
  double sum_max_and_swap(std::span<std::int64_t> words, double value, const int neighbour[2], const std::vector<double> out[2],
                          const std::size_t*, Receiver& receiver) override {
    const StepEndPost mine{words.data(), value, out};
    team_.posted(rank_) = &mine;
    team_.barrier();
    const auto* first = static_cast<const StepEndPost*>(team_.posted(0));
    integers_.assign(first->words, first->words + words.size());
    double largest = first->value;
    for (int r = 1; r < size(); ++r) {
      const auto* theirs = static_cast<const StepEndPost*>(team_.posted(r));
      for (std::size_t i = 0; i < words.size(); ++i) integers_[i] += theirs->words[i];
      largest = std::max(largest, theirs->value);
    }
    // What arrives from the low neighbour is what it sent towards its high side, and the reverse.
    for (int d = 0; d < 2; ++d)
      if (neighbour[d] >= 0) receiver.receive(d, static_cast<const StepEndPost*>(team_.posted(neighbour[d]))->out[1 - d]);
    team_.barrier();
    std::copy(integers_.begin(), integers_.end(), words.begin());
    return largest;
  }

 private:
  struct StepEndPost {
    const std::int64_t* words;
    double value;
    const std::vector<double>* out;
  };

  // Into a buffer kept between calls: a step reduces every few microseconds (the wall loads, the
  // rebuild criterion), and allocation there is what the engine's time loop avoids elsewhere.
  template <class T>
  void reduce(std::span<T> values, Op op) {
    team_.posted(rank_) = values.data();
    team_.barrier();
    std::vector<T>& result = buffer(T{});
    result.assign(static_cast<const T*>(team_.posted(0)), static_cast<const T*>(team_.posted(0)) + values.size());
    for (int r = 1; r < size(); ++r) {
      const T* theirs = static_cast<const T*>(team_.posted(r));
      for (std::size_t i = 0; i < values.size(); ++i) result[i] = combine(result[i], theirs[i], op);
    }
    team_.barrier();
    std::copy(result.begin(), result.end(), values.begin());
  }

  std::vector<double>& buffer(double) { return doubles_; }
  std::vector<std::int64_t>& buffer(std::int64_t) { return integers_; }

  ThreadTeam& team_;
  const int rank_;
  std::vector<double> doubles_;
  std::vector<std::int64_t> integers_;
};

thread_local Communicator* thread_rank_communicator = nullptr;

}  // namespace

Communicator& world() {
  if (thread_rank_communicator) return *thread_rank_communicator;
  if (Communicator* mpi = mpi_world()) return *mpi;
  static SerialCommunicator serial;
  return serial;
}

bool in_thread_ranks() { return thread_rank_communicator != nullptr; }

int run_as_thread_ranks(int ranks, const std::function<int()>& body) {
  if (ranks < 1) throw std::invalid_argument("run_as_thread_ranks: at least one rank");
  if (in_thread_ranks() || mpi_world()) throw std::logic_error("run_as_thread_ranks: already a rank of a decomposed run");
  ThreadTeam team(ranks);
  std::vector<int> status(static_cast<std::size_t>(ranks), 0);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranks));
  const auto work = [&](int rank) {
    ThreadCommunicator communicator(team, rank);
    thread_rank_communicator = &communicator;
    try {
      status[static_cast<std::size_t>(rank)] = body();
    } catch (const TeamAborted&) {
      // Another rank failed first; its error is the one to report.
    } catch (...) {
      errors[static_cast<std::size_t>(rank)] = std::current_exception();
      team.abort();
    }
    thread_rank_communicator = nullptr;
  };
  std::vector<std::thread> threads;
  for (int r = 1; r < ranks; ++r) threads.emplace_back(work, r);
  work(0);  // rank 0 on the calling thread
  for (auto& t : threads) t.join();
  for (const auto& error : errors)
    if (error) std::rethrow_exception(error);
  return status[0];
}

}  // namespace pebbledem::parallel
