#pragma once
// BoundedQueue: a queue between two threads that never grows past its capacity.
//
//   push()            blocks while full (a file read as fast as possible loses nothing)
//   push_drop_oldest  never blocks: when full, the oldest items are dropped (how many: returned)
//                     (a live camera must not wait: an old frame is worth less than a new one)
//   pop()             blocks until an item, or false once closed and empty; rethrows the
//                     producer's failure (fail())
//   close()           the producer is done: later pushes are refused (false)
//   cancel()          stop both ways: every push returns false, pop returns false at once
//                     (what is still queued is dropped)
// Header-only (a template); used by `analyze` (decode → front end) and `watch` (camera → flow
// → pose).
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <utility>

namespace oad2d {

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity > 0 ? capacity : 1) {}

  bool push(T value) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return items_.size() < capacity_ || cancelled_; });
    if (cancelled_ || closed_) return false;
    items_.push_back(std::move(value));
    not_empty_.notify_one();
    return true;
  }
  // The number of older items dropped to make room (0 also when refused: closed or cancelled).
  std::size_t push_drop_oldest(T value) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (cancelled_ || closed_) return 0;
    std::size_t dropped = 0;
    while (items_.size() >= capacity_) {
      items_.pop_front();
      ++dropped;
    }
    items_.push_back(std::move(value));
    not_empty_.notify_one();
    return dropped;
  }
  bool pop(T& out) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return !items_.empty() || closed_ || cancelled_; });
    if (cancelled_) return false;
    if (items_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return false;
    }
    out = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return true;
  }
  void close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
  }
  void fail(std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = e;
    closed_ = true;
    not_empty_.notify_all();
  }
  void cancel() {
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
    not_full_.notify_all();
    not_empty_.notify_all();
  }
  // A new bound (≥ 1); items beyond it are dropped by the next push_drop_oldest.
  void set_capacity(std::size_t capacity) {
    std::lock_guard<std::mutex> lock(mutex_);
    capacity_ = capacity > 0 ? capacity : 1;
    not_full_.notify_all();
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }

 private:
  std::size_t capacity_;
  std::deque<T> items_;
  mutable std::mutex mutex_;
  std::condition_variable not_full_, not_empty_;
  bool closed_ = false, cancelled_ = false;
  std::exception_ptr error_;
};

}  // namespace oad2d
