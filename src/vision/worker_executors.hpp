#pragma once
// WorkerExecutors: one TfliteExecutor per worker thread of a TaskPool (executors cannot be
// shared between threads), for the front end's networks (PoseLandmarkModel, PoseDetector).
// Worker 0 (the caller) has its executor at once; the other workers' executors and threads
// are built the first time run() has more than one task, so that a one-person video pays
// nothing for them. Torch-free header.
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "oad2d/core/task_pool.hpp"
#include "oad2d/vision/tflite_executor.hpp"

namespace oad2d::vision {

class WorkerExecutors {
 public:
  WorkerExecutors(const TfliteModel& model, const TfliteExecutorOptions& options, int workers);

  TfliteExecutor& first() { return *execs_.front(); }
  const TfliteExecutor& first() const { return *execs_.front(); }
  int workers() const { return workers_; }
  // Tasks 0..n−1 (TaskPool::run), each given the executor of the worker that runs it.
  void run(std::size_t n, const std::function<void(std::size_t task, TfliteExecutor& exec)>& task);

 private:
  std::vector<std::unique_ptr<TfliteExecutor>> execs_;
  std::unique_ptr<TaskPool> pool_;
  std::unique_ptr<TfliteModel> model_;  // kept for the executors built later
  TfliteExecutorOptions options_;
  int workers_ = 1;
};

}  // namespace oad2d::vision
