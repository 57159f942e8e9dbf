#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <future>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "io/background_writer.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace io_background_writer_test {

using namespace pebbledem;
using namespace std::chrono_literals;

// A job that holds the writer's thread until the test lets it go.
struct Gate {
  std::promise<void> open;
  std::shared_future<void> opened = open.get_future().share();
  std::function<void()> job() {
    return [f = opened] { f.wait(); };
  }
};

// Whether `f` finishes within `limit`: a writer that waits where it should not makes it time out
// instead of hanging the test.
template <class F>
bool finishes_within(std::future<F>& f, std::chrono::milliseconds limit) {
  return f.wait_for(limit) == std::future_status::ready;
}

TEST(BackgroundWriter, RunsJobsInTheOrderSubmitted) {
  std::vector<int> order;
  {
    io::BackgroundWriter writer;
    for (int k = 0; k < 50; ++k) writer.submit([&order, k] { order.push_back(k); });
    writer.drain();
    ASSERT_EQ(order.size(), 50u);
  }
  for (int k = 0; k < 50; ++k) EXPECT_EQ(order[static_cast<std::size_t>(k)], k);
}

TEST(BackgroundWriter, RunsJobsOnAnotherThread) {
  io::BackgroundWriter writer;
  std::thread::id ran_on;
  writer.submit([&ran_on] { ran_on = std::this_thread::get_id(); });
  writer.drain();
  EXPECT_NE(ran_on, std::this_thread::get_id());
}

// The loop must not wait while a job is being written and the queue has room. A writer that woke
// waiting submitters only when a job finished made the second of two quick submits (a snapshot and
// its .pvd) wait for the first job whenever it came before the writer had taken that job out of
// the queue: each round below submits right behind a job that stays running.
TEST(BackgroundWriter, SubmitGoesOnWhileAJobRunsAndTheQueueHasRoom) {
  for (int round = 0; round < 20; ++round) {
    io::BackgroundWriter writer(1);
    std::promise<void> gate;
    writer.submit([opened = gate.get_future().share()] { opened.wait(); });
    // The first job runs until the second submit has returned, or 2 s at most (a wrong writer
    // waits for it, and the test fails instead of hanging).
    std::promise<void> returned;
    std::thread valve([&gate, done = returned.get_future()] {
      done.wait_for(2000ms);
      gate.set_value();
    });
    const auto start = std::chrono::steady_clock::now();
    writer.submit([] {});  // right behind the first: often before the writer has taken it
    const auto waited = std::chrono::steady_clock::now() - start;
    returned.set_value();
    valve.join();
    writer.drain();
    ASSERT_LT(waited, 1000ms) << "round " << round << ": submit waited for the running job with the queue empty";
  }
}

// The bound: with one job running and `max_queued` waiting, a further submit waits for a slot.
TEST(BackgroundWriter, SubmitWaitsWhenTheQueueIsFull) {
  io::BackgroundWriter writer(1);
  Gate gate;
  std::atomic<bool> started{false};
  writer.submit([&started, f = gate.opened] {
    started = true;
    f.wait();
  });
  while (!started) std::this_thread::sleep_for(1ms);
  writer.submit([] {});  // queued
  std::atomic<bool> third_ran{false};
  auto third = std::async(std::launch::async, [&] { writer.submit([&third_ran] { third_ran = true; }); });
  EXPECT_FALSE(finishes_within(third, 200ms)) << "a third job was queued past the bound";
  gate.open.set_value();
  EXPECT_TRUE(finishes_within(third, 5000ms));
  writer.drain();
  EXPECT_TRUE(third_ran);
}

TEST(BackgroundWriter, AFailedJobsErrorComesBackOnceAndTheJobsBehindItAreDropped) {
  io::BackgroundWriter writer(1);
  Gate gate;
  writer.submit(gate.job());
  writer.submit([] { throw std::runtime_error("particles_0003.vtu: no space left on device"); });
  gate.open.set_value();
  try {
    writer.drain();
    ADD_FAILURE() << "drain() did not rethrow the job's error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "particles_0003.vtu: no space left on device");
  }
  EXPECT_NO_THROW(writer.drain());  // reported once
  bool ran = false;
  writer.submit([&ran] { ran = true; });  // the writer goes on for what comes next
  writer.drain();
  EXPECT_TRUE(ran);
}

TEST(BackgroundWriter, TheNextSubmitRethrowsAnEarlierError) {
  io::BackgroundWriter writer(1);
  writer.submit([] { throw std::runtime_error("checkpoint.bin: write failed"); });
  // The job fails on the writer's thread; the next submit that sees it rethrows it.
  bool threw = false;
  for (int k = 0; k < 200 && !threw; ++k) {
    try {
      writer.submit([] {});
      std::this_thread::sleep_for(5ms);
    } catch (const std::runtime_error& e) {
      threw = true;
      EXPECT_STREQ(e.what(), "checkpoint.bin: write failed");
    }
  }
  EXPECT_TRUE(threw);
}

TEST(BackgroundWriter, DestructorFinishesTheQueuedJobs) {
  std::atomic<int> done{0};
  {
    io::BackgroundWriter writer(4);
    for (int k = 0; k < 5; ++k)
      writer.submit([&done] {
        std::this_thread::sleep_for(10ms);
        ++done;
      });
  }
  EXPECT_EQ(done, 5);
}

TEST(BackgroundWriter, SyncOutputRunsJobsInTheCaller) {
  ::setenv("PEBBLEDEM_SYNC_OUTPUT", "1", 1);
  io::BackgroundWriter writer;
  ::unsetenv("PEBBLEDEM_SYNC_OUTPUT");
  EXPECT_TRUE(writer.synchronous());
  std::thread::id ran_on;
  writer.submit([&ran_on] { ran_on = std::this_thread::get_id(); });
  EXPECT_EQ(ran_on, std::this_thread::get_id());
  EXPECT_THROW(writer.submit([] { throw std::runtime_error("x"); }), std::runtime_error);
}

TEST(BackgroundWriter, ABufferIsReleasedOnceNoJobHoldsIt) {
  io::BackgroundWriter writer(1);
  auto buffer = std::make_shared<std::vector<double>>(1000, 1.0);
  EXPECT_TRUE(io::released_by_jobs(buffer));
  Gate gate;
  writer.submit([b = buffer, f = gate.opened] {
    f.wait();
    (void)b->size();
  });
  EXPECT_FALSE(io::released_by_jobs(buffer));
  gate.open.set_value();
  writer.drain();
  EXPECT_TRUE(io::released_by_jobs(buffer));
}

}  // namespace io_background_writer_test
}  // namespace
