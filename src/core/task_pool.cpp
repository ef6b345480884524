#include "oad2d/core/task_pool.hpp"

#include <cstdint>
#include <utility>

namespace oad2d {

TaskPool::TaskPool(int workers) {
  try {
    for (int w = 1; w < workers; ++w) threads_.emplace_back([this, w] { worker_loop(w); });
  } catch (...) {  // the threads already started must be joined before the error leaves
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    work_ready_.notify_all();
    for (auto& t : threads_) t.join();
    throw;
  }
}

TaskPool::~TaskPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  for (auto& t : threads_) t.join();
}

bool TaskPool::take(std::size_t& task) {
  if (!task_ || next_ >= count_) return false;
  task = next_++;
  return true;
}

void TaskPool::finish_one(std::exception_ptr error) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (error && !error_) error_ = error;
  if (--pending_ == 0) work_done_.notify_all();
}

void TaskPool::worker_loop(int worker) {
  std::uint64_t seen = 0;
  for (;;) {
    std::size_t task = 0;
    const Task* fn = nullptr;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      work_ready_.wait(lock, [&] { return stopping_ || (generation_ != seen && task_ && next_ < count_); });
      if (stopping_) return;
      if (!take(task)) {  // another worker took the last task of this run
        seen = generation_;
        continue;
      }
      fn = task_;
    }
    std::exception_ptr error;
    try {
      (*fn)(task, worker);
    } catch (...) {
      error = std::current_exception();
    }
    finish_one(error);
  }
}

void TaskPool::run(std::size_t n, const Task& task) {
  if (n == 0) return;
  if (threads_.empty() || n == 1) {  // nothing to share: no locking, no wake-ups
    std::exception_ptr first;
    for (std::size_t k = 0; k < n; ++k) {
      try {
        task(k, 0);
      } catch (...) {
        if (!first) first = std::current_exception();
      }
    }
    if (first) std::rethrow_exception(first);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    task_ = &task;
    next_ = 0;
    count_ = n;
    pending_ = n;
    error_ = nullptr;
    ++generation_;
  }
  work_ready_.notify_all();
  for (;;) {  // the caller works too
    std::size_t k = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!take(k)) break;
    }
    std::exception_ptr error;
    try {
      task(k, 0);
    } catch (...) {
      error = std::current_exception();
    }
    finish_one(error);
  }
  std::unique_lock<std::mutex> lock(mutex_);
  work_done_.wait(lock, [&] { return pending_ == 0; });
  task_ = nullptr;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

}  // namespace oad2d
