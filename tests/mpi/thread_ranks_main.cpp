// The main of the split-run tests on thread ranks (tests/CMakeLists.txt): the same tests as under
// mpirun (tests/mpi/test_*.cpp), each body run at once on PEBBLEDEM_TEST_RANKS threads of this
// process (2 unless set), each thread one rank of parallel::run_as_thread_ranks. Needs no MPI.
#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>

#include "decomposed_bed.h"
#include "parallel/communicator.h"

namespace pebbledem::mpitest {

void on_ranks(void (*body)()) {
  const char* given = std::getenv("PEBBLEDEM_TEST_RANKS");
  const int ranks = given ? std::atoi(given) : 2;
  ASSERT_GE(ranks, 1) << "PEBBLEDEM_TEST_RANKS=" << given;
  try {
    parallel::run_as_thread_ranks(ranks, [body] {
      body();
      // A fatal assertion returned from the body, maybe between two collective calls: stop the
      // other ranks rather than leave them waiting (gtest has the failure already).
      if (::testing::Test::HasFatalFailure()) throw std::runtime_error("a rank stopped at a fatal failure");
      return 0;
    });
  } catch (const std::exception& e) {
    if (!::testing::Test::HasFatalFailure()) ADD_FAILURE() << "a thread rank threw: " << e.what();
  }
}

}  // namespace pebbledem::mpitest

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
