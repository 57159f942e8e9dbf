#include "io/background_writer.h"

#include <cstdlib>
#include <iostream>

namespace pebbledem::io {
namespace {

bool sync_output_requested() {
  const char* v = std::getenv("PEBBLEDEM_SYNC_OUTPUT");
  return v && *v && std::string(v) != "0";
}

}  // namespace

BackgroundWriter::BackgroundWriter(std::size_t max_queued)
    : max_queued_(max_queued), synchronous_(sync_output_requested()) {
  if (!synchronous_) thread_ = std::thread([this] { work(); });
}

BackgroundWriter::~BackgroundWriter() {
  if (thread_.joinable()) {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    changed_.notify_all();
    thread_.join();  // the worker empties the queue first
  }
  if (error_) {
    try {
      std::rethrow_exception(error_);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
    } catch (...) {
      std::cerr << "error: an output job failed\n";
    }
  }
}

void BackgroundWriter::rethrow_locked(std::unique_lock<std::mutex>& lock) {
  if (!error_) return;
  std::exception_ptr e = error_;
  error_ = nullptr;  // reported once
  lock.unlock();
  std::rethrow_exception(e);
}

void BackgroundWriter::submit(std::function<void()> job) {
  if (synchronous_) {
    job();
    return;
  }
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return error_ || queue_.size() < max_queued_ || (!running_ && queue_.empty()); });
  rethrow_locked(lock);
  queue_.push_back(std::move(job));
  lock.unlock();
  changed_.notify_all();
}

void BackgroundWriter::drain() {
  if (synchronous_) return;
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return error_ || (queue_.empty() && !running_); });
  rethrow_locked(lock);
}

void BackgroundWriter::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, nothing left
    std::function<void()> job = std::move(queue_.front());
    queue_.pop_front();
    running_ = true;
    lock.unlock();
    changed_.notify_all();  // a slot is free: a submit waiting for one goes on
    std::exception_ptr failure;
    try {
      job();
    } catch (...) {
      failure = std::current_exception();
    }
    job = nullptr;  // the copies it held go now, not when the next job comes
    lock.lock();
    running_ = false;
    if (failure) {
      if (!error_) error_ = failure;
      queue_.clear();  // what came after the failed file is not written either
    }
    changed_.notify_all();
  }
}

}  // namespace pebbledem::io
