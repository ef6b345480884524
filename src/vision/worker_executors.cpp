#include "oad2d/vision/worker_executors.hpp"

#include <algorithm>

namespace oad2d::vision {

WorkerExecutors::WorkerExecutors(const TfliteModel& model, const TfliteExecutorOptions& options, int workers)
    : options_(options), workers_(std::max(1, workers)) {
  execs_.push_back(std::make_unique<TfliteExecutor>(model, options));
  if (workers_ > 1) model_ = std::make_unique<TfliteModel>(model);
}

void WorkerExecutors::run(std::size_t n, const std::function<void(std::size_t, TfliteExecutor&)>& task) {
  if (n <= 1) {  // nothing to share: worker 0 alone, nothing started
    for (std::size_t k = 0; k < n; ++k) task(k, *execs_.front());
    return;
  }
  if (!pool_) {
    while (int(execs_.size()) < workers_) execs_.push_back(std::make_unique<TfliteExecutor>(*model_, options_));
    pool_ = std::make_unique<TaskPool>(workers_);
  }
  pool_->run(n, [&](std::size_t k, int worker) { task(k, *execs_[std::size_t(worker)]); });
}

}  // namespace oad2d::vision
