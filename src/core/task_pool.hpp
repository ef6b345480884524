#pragma once
// TaskPool: a few worker threads that share the tasks of one call and sleep between calls.
//
// Why our own: the front end hands a frame's people to the landmark network in a handful of
// coarse tasks (one small batch each, ~10–30 ms), and every task must know which worker runs
// it, because each worker owns its own copy of the network (executors are not shareable
// between threads). The workers wait on a condition variable — they never spin — so a busy
// machine loses nothing to them (LibTorch's OpenMP team, by contrast, spins between its
// fine-grained parallel regions: docs/speed.md). oneTBB would also do, at the price of a
// dependency whose workers spin before they sleep.
//
//   oad2d::TaskPool pool(2);                      // the caller + 1 thread
//   pool.run(chunks.size(), [&](std::size_t task, int worker) { nets[worker].run(chunks[task]); });
//
// run() returns when every task has finished; the first exception a task threw is rethrown
// in the caller (the other tasks still run to the end). Not reentrant: one run() at a time.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace oad2d {

class TaskPool {
 public:
  using Task = std::function<void(std::size_t task, int worker)>;

  // `workers` ≥ 1 counts the calling thread: TaskPool(1) starts no thread and runs inline.
  explicit TaskPool(int workers);
  ~TaskPool();
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  int workers() const { return static_cast<int>(threads_.size()) + 1; }
  // Tasks 0..n−1, each exactly once, on the caller (worker 0) and the pool's threads.
  void run(std::size_t n, const Task& task);

 private:
  void worker_loop(int worker);
  bool take(std::size_t& task);  // next task index of the current run, under mutex_
  void finish_one(std::exception_ptr error);

  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable work_ready_, work_done_;
  const Task* task_ = nullptr;
  std::size_t next_ = 0, count_ = 0, pending_ = 0;
  std::uint64_t generation_ = 0;
  std::exception_ptr error_;
  bool stopping_ = false;
};

}  // namespace oad2d
