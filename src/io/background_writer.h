#pragma once
// Output that never stalls the time loop: a run's snapshots, contact tables and checkpoints are
// formatted and written by one thread of their own while the loop steps on. The loop pays only
// for the copy of what a job writes (taken when it is submitted, so the job sees the bed as it was
// at that step) and hands the job over.
//
// Jobs run one at a time in the order they were submitted, so a file that names another (the .pvd
// index its snapshot, a checkpoint the snapshots it counts) is written after it. At most
// `max_queued` jobs wait behind the running one; a further submit waits for a slot, which bounds
// the memory the copies hold when a run asks for outputs faster than the disk takes them.
//
// A job that throws stops nothing at once: its error (the file it was writing, what failed) comes
// back to the loop from the next submit() or drain(), which rethrow it, and the jobs queued after
// it are dropped (each file is written through AtomicFile: the previous version stays, or none).
// PEBBLEDEM_SYNC_OUTPUT=1 runs every job in the caller instead, for comparison (bench/).
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace pebbledem::io {

class BackgroundWriter {
 public:
  explicit BackgroundWriter(std::size_t max_queued = 1);
  BackgroundWriter(const BackgroundWriter&) = delete;
  BackgroundWriter& operator=(const BackgroundWriter&) = delete;
  // Finishes the queued jobs. An error no one collected is printed on stderr (a destructor cannot
  // throw; the run that owns the writer is ending anyway, normally because of another error).
  ~BackgroundWriter();

  // Queues a job (or runs it here when synchronous). Rethrows an earlier job's error first.
  void submit(std::function<void()> job);
  // Waits until every job submitted so far has finished; rethrows the first error.
  void drain();
  // Whether jobs run in the caller (PEBBLEDEM_SYNC_OUTPUT set, or made so).
  bool synchronous() const { return synchronous_; }

 private:
  void work();
  void rethrow_locked(std::unique_lock<std::mutex>& lock);

  const std::size_t max_queued_;
  const bool synchronous_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::function<void()>> queue_;
  bool running_ = false;  // a job is out of the queue and running
  bool stopping_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the members above exist
};

// Whether the jobs have let go of `buffer` (the caller holds the only reference left), with
// everything they did with it done before the caller writes to it again: the loop refills such a
// buffer (a snapshot's or a checkpoint's copy) instead of allocating a fresh one each time, whose
// page faults, and the unmapping when the writer freed it, cost the loop more than the copy.
template <class T>
bool released_by_jobs(const std::shared_ptr<T>& buffer) {
  if (buffer.use_count() != 1) return false;
  // Pairs with the release of the job's reference (shared_ptr's decrement).
  std::atomic_thread_fence(std::memory_order_acquire);
  return true;
}

// A copy that the loop refills for each output and a job then writes from: one allocation for the
// run, not one per output (see released_by_jobs).
template <class T>
class RefilledBuffer {
 public:
  // The buffer to refill, once the jobs have let go of it (waiting for the writer if one holds it).
  T& refill(BackgroundWriter& writer) {
    if (!released_by_jobs(buffer_)) writer.drain();
    return *buffer_;
  }
  // What a job captures to write from.
  std::shared_ptr<const T> share() const { return buffer_; }

 private:
  std::shared_ptr<T> buffer_ = std::make_shared<T>();
};

}  // namespace pebbledem::io
