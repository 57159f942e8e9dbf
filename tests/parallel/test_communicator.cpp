// The thread ranks' communicator (parallel/communicator.h) against what each collective must give,
// on 2, 3 and 5 thread ranks (more ranks than this machine's cores: the barrier must yield).
// Tolerance: none (exact values; double sums combine in rank order, so exactly one result).
#include "parallel/communicator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace parallel_communicator_test {

using namespace pebbledem;
using parallel::Communicator;

namespace {

// Runs `body(rank, size)` on `ranks` thread ranks and counts the ranks whose checks all passed.
template <class Body>
int ranks_passing(int ranks, Body body) {
  std::atomic<int> passed{0};
  parallel::run_as_thread_ranks(ranks, [&] {
    Communicator& c = parallel::world();
    if (body(c.rank(), c.size(), c)) ++passed;
    return 0;
  });
  return passed.load();
}

}  // namespace

TEST(ThreadRanks, ReductionsGatherAndBroadcastGiveEveryRankTheSameAnswer) {
  for (int n : {2, 3, 5}) {
    const int ok = ranks_passing(n, [](int r, int size, Communicator& c) {
      bool good = parallel::in_thread_ranks() && size > 1;
      std::vector<std::int64_t> v{r, -r, 10 * r + 1};
      c.all_reduce(std::span<std::int64_t>(v), Communicator::Op::sum);
      const std::int64_t s = size * (size - 1) / 2;
      good = good && v[0] == s && v[1] == -s && v[2] == 10 * s + size;
      std::vector<std::int64_t> m{r, -r};
      c.all_reduce(std::span<std::int64_t>(m), Communicator::Op::max);
      good = good && m[0] == size - 1 && m[1] == 0;
      c.all_reduce(std::span<std::int64_t>(m), Communicator::Op::min);
      good = good && m[0] == size - 1;  // already equal everywhere
      // 0.1 + 0.2 + ... in rank order: the same double on every rank, the rank-order sum's.
      double x = 0.1 * (r + 1);
      c.all_reduce(std::span<double>(&x, 1), Communicator::Op::sum);
      double expected = 0.1;
      for (int k = 1; k < size; ++k) expected += 0.1 * (k + 1);
      good = good && x == expected;
      const auto all = c.all_gather(static_cast<double>(r * r));
      for (int k = 0; k < size; ++k) good = good && all[static_cast<std::size_t>(k)] == k * k;
      std::vector<char> bytes;
      if (r == size - 1) bytes = {'h', 'i', '!'};
      c.broadcast(bytes, size - 1);
      good = good && std::string(bytes.begin(), bytes.end()) == "hi!";
      const std::string mine(static_cast<std::size_t>(r + 1), static_cast<char>('a' + r));
      const auto gathered = c.gather(std::span<const char>(mine.data(), mine.size()), 0);
      std::string want;
      for (int k = 0; k < size; ++k) want += std::string(static_cast<std::size_t>(k + 1), static_cast<char>('a' + k));
      good = good && (r == 0 ? std::string(gathered.begin(), gathered.end()) == want : gathered.empty());
      c.begin_max(r == 1 ? 7.5 : 1.0);
      c.barrier();  // another collective between the two halves
      good = good && c.end_max() == 7.5;
      return good;
    });
    EXPECT_EQ(ok, n) << n << " ranks";
  }
}

TEST(ThreadRanks, AllToAllAndNeighbourSwapDeliverEachMessageToItsRank) {
  for (int n : {2, 3, 5}) {
    const int ok = ranks_passing(n, [](int r, int size, Communicator& c) {
      std::vector<std::vector<double>> send(static_cast<std::size_t>(size)), recv;
      for (int to = 0; to < size; ++to) send[static_cast<std::size_t>(to)] = std::vector<double>(static_cast<std::size_t>(to), 100.0 * r + to);
      c.all_to_all(send, recv);
      bool good = recv.size() == static_cast<std::size_t>(size);
      for (int from = 0; from < size && good; ++from)
        good = recv[static_cast<std::size_t>(from)] == std::vector<double>(static_cast<std::size_t>(r), 100.0 * from + r);
      // A ring: low neighbour r - 1, high r + 1, none past the ends. What comes from the low
      // neighbour is what it sent towards its high side.
      const int neighbour[2] = {r > 0 ? r - 1 : -1, r + 1 < size ? r + 1 : -1};
      const std::vector<double> out[2] = {{static_cast<double>(r), 0.0}, {static_cast<double>(r), 1.0}};
      std::vector<double> in[2] = {{42.0}, {42.0}};
      c.swap_with_neighbours(neighbour, out, in);
      good = good && (r > 0 ? in[0] == std::vector<double>{static_cast<double>(r - 1), 1.0} : in[0].empty());
      good = good && (r + 1 < size ? in[1] == std::vector<double>{static_cast<double>(r + 1), 0.0} : in[1].empty());
      return good;
    });
    EXPECT_EQ(ok, n) << n << " ranks";
  }
}

// What a step's end receives, side by side.
struct Received final : Communicator::Receiver {
  std::vector<double> from[2];
  int calls[2] = {0, 0};
  void receive(int side, std::span<const double> values) noexcept override {
    from[side].assign(values.begin(), values.end());
    ++calls[side];
  }
};

// The thread ranks' one meeting for a step's end (the words summed, the largest value, the swap
// handed to a receiver straight from the neighbour's buffer) against the values each must be and
// against the three calls it stands for (the base class's sum_max_and_swap, as MPI's runs), on a
// line and on a ring (wrapped: with 2 ranks both sides are the same neighbour).
TEST(ThreadRanks, AStepEndMeetingGivesWhatTheSumTheMaxAndTheSwapGiveApart) {
  for (bool ring : {false, true})
    for (int n : {2, 3, 5}) {
      const int ok = ranks_passing(n, [ring](int r, int size, Communicator& c) {
        const int low = r > 0 ? r - 1 : ring ? size - 1 : -1, high = r + 1 < size ? r + 1 : ring ? 0 : -1;
        const int neighbour[2] = {low, high};
        const std::vector<double> out[2] = {{static_cast<double>(r), 0.0, 7.0}, {static_cast<double>(r), 1.0}};
        const std::size_t known[2] = {low >= 0 ? 2u : 0u, high >= 0 ? 3u : 0u};
        std::vector<std::int64_t> words = {r, -3 * r, std::int64_t{1} << 40};
        std::vector<std::int64_t> words_apart = words;
        Received fused, apart;
        const double largest = c.sum_max_and_swap(words, 10.0 - r * r, neighbour, out, known, fused);
        const double largest_apart = c.Communicator::sum_max_and_swap(words_apart, 10.0 - r * r, neighbour, out, known, apart);
        const std::int64_t ranks_sum = size * (size - 1) / 2;
        bool good = words == std::vector<std::int64_t>{ranks_sum, -3 * ranks_sum, size * (std::int64_t{1} << 40)};
        good = good && words_apart == words && largest == 10.0 && largest_apart == largest;
        for (int d = 0; d < 2; ++d) {
          // From the low neighbour what it sent towards its high side, and the reverse; nothing without one.
          const std::vector<double> expected = neighbour[d] < 0 ? std::vector<double>{}
                                               : d == 0       ? std::vector<double>{static_cast<double>(low), 1.0}
                                                              : std::vector<double>{static_cast<double>(high), 0.0, 7.0};
          good = good && fused.from[d] == expected && apart.from[d] == expected;
          good = good && fused.calls[d] == (neighbour[d] < 0 ? 0 : 1) && apart.calls[d] == fused.calls[d];
        }
        return good;
      });
      EXPECT_EQ(ok, n) << n << " ranks, " << (ring ? "ring" : "line");
    }
}

// Outside any ranks, the one-rank communicator's step end: its own words and value, and its own
// messages back from a neighbour that is itself (a periodic axis on one rank).
TEST(ThreadRanks, AOneRankStepEndReturnsItsOwnValuesAndMessages) {
  Communicator& c = parallel::world();
  ASSERT_EQ(c.size(), 1);
  const int neighbour[2] = {0, 0};
  const std::vector<double> out[2] = {{1.0}, {2.0, 3.0}};
  const std::size_t known[2] = {2, 1};
  std::vector<std::int64_t> words = {5, -6};
  Received got;
  EXPECT_EQ(c.sum_max_and_swap(words, -4.5, neighbour, out, known, got), -4.5);
  EXPECT_EQ(words, (std::vector<std::int64_t>{5, -6}));
  EXPECT_EQ(got.from[0], (std::vector<double>{2.0, 3.0}));
  EXPECT_EQ(got.from[1], (std::vector<double>{1.0}));
}

// A rank that fails must not leave the others waiting: they stop at their next collective call and
// the failing rank's exception comes out of run_as_thread_ranks (the lowest failing rank's).
TEST(ThreadRanks, ARankThatThrowsStopsTheOthersAndItsErrorComesOut) {
  std::atomic<int> stopped{0};
  try {
    parallel::run_as_thread_ranks(3, [&] {
      Communicator& c = parallel::world();
      try {
        c.barrier();
        if (c.rank() == 2) throw std::invalid_argument("rank 2 gave up");
        for (int k = 0; k < 1000000; ++k) c.barrier();  // would never end without rank 2
      } catch (const parallel::TeamAborted&) {
        ++stopped;  // at the first barrier or a later one, whichever it was in when rank 2 failed
        throw;
      }
      return 0;
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "rank 2 gave up");
  }
  EXPECT_EQ(stopped.load(), 2);
  EXPECT_FALSE(parallel::in_thread_ranks());
  EXPECT_EQ(parallel::world().size(), 1);  // back to the one-rank communicator
}

}  // namespace parallel_communicator_test
}  // namespace
