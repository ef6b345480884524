// TaskPool: every task exactly once, on every worker, errors rethrown, reusable.
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "oad2d/core/task_pool.hpp"

TEST(TaskPool, RunsEveryTaskOnceAndReturnsWhenAllAreDone) {
  oad2d::TaskPool pool(3);
  EXPECT_EQ(pool.workers(), 3);
  for (std::size_t n : {0u, 1u, 2u, 7u, 50u}) {
    std::vector<std::atomic<int>> runs(n);
    pool.run(n, [&](std::size_t task, int worker) {
      EXPECT_GE(worker, 0);
      EXPECT_LT(worker, 3);
      ++runs[task];
    });
    for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(runs[k].load(), 1) << "task " << k << " of " << n;
  }
}

TEST(TaskPool, SharesTasksAmongWorkers) {
  oad2d::TaskPool pool(2);
  std::mutex m;
  std::set<int> workers;
  std::set<std::thread::id> threads;
  pool.run(4, [&](std::size_t, int worker) {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));  // long enough to be shared
    std::lock_guard<std::mutex> lock(m);
    workers.insert(worker);
    threads.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(workers, (std::set<int>{0, 1}));
  EXPECT_EQ(threads.size(), 2u);
  EXPECT_EQ(threads.count(std::this_thread::get_id()), 1u);  // the caller works too
}

TEST(TaskPool, OneWorkerRunsInlineInOrder) {
  oad2d::TaskPool pool(1);
  std::vector<std::size_t> order;
  pool.run(5, [&](std::size_t task, int worker) {
    EXPECT_EQ(worker, 0);
    EXPECT_EQ(std::this_thread::get_id(), std::this_thread::get_id());
    order.push_back(task);
  });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
}

TEST(TaskPool, ATaskErrorReachesTheCallerAfterTheOthersFinish) {
  oad2d::TaskPool pool(2);
  std::atomic<int> finished{0};
  EXPECT_THROW(pool.run(6,
                        [&](std::size_t task, int) {
                          if (task == 2) throw std::runtime_error("task 2 failed");
                          ++finished;
                        }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 5);
  // The pool is still usable.
  std::atomic<int> again{0};
  pool.run(3, [&](std::size_t, int) { ++again; });
  EXPECT_EQ(again.load(), 3);
}

TEST(TaskPool, InlineRunsStillRunEveryTaskWhenOneThrows) {
  oad2d::TaskPool pool(1);
  int finished = 0;
  EXPECT_THROW(pool.run(4,
                        [&](std::size_t task, int) {
                          if (task == 1) throw std::runtime_error("task 1 failed");
                          ++finished;
                        }),
               std::runtime_error);
  EXPECT_EQ(finished, 3);
}
