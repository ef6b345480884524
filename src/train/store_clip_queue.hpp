#pragma once
// eval-videos' clip queue shared by ranks (eval/video_benchmark.hpp's SharedClipQueue) over
// the run's c10d TCPStore (nn/distributed.hpp). Store keys: "clips/next" (the claim counter),
// "clips/claimed/<p>" (the rank that took position p), "clips/posted/<p>" (its outcome) and
// "alive/<rank>" (a heartbeat counter each rank bumps twice a second from a thread of its own).
// A claimer whose heartbeat has not moved for the group's DistEnv::lost_after_s
// (OAD2D_DIST_LOST_AFTER, default 30 s) is lost.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "oad2d/eval/video_benchmark.hpp"
#include "oad2d/nn/distributed.hpp"

namespace oad2d::train {

class StoreClipQueue : public eval::SharedClipQueue {
 public:
  explicit StoreClipQueue(std::shared_ptr<nn::ProcessGroup> group);
  ~StoreClipQueue() override;
  StoreClipQueue(const StoreClipQueue&) = delete;
  StoreClipQueue& operator=(const StoreClipQueue&) = delete;

  int rank() const override { return group_->rank(); }
  int world() const override { return group_->world(); }
  std::optional<std::size_t> claim(std::size_t n) override;
  void post(std::size_t position, const std::string& outcome) override;
  std::optional<std::string> posted(std::size_t position) override;
  bool claimer_lost(std::size_t position) override;

 private:
  using Clock = std::chrono::steady_clock;
  void beat();

  std::shared_ptr<nn::ProcessGroup> group_;
  double lost_after_s_;
  std::mutex mutex_;  // the bookkeeping below
  std::map<int, std::pair<std::int64_t, Clock::time_point>> last_beat_;  // rank → (counter, when it last moved)
  std::map<std::size_t, Clock::time_point> unclaimed_since_;             // counted but not yet marked
  std::atomic<bool> stop_{false};
  std::mutex beat_mutex_;
  std::condition_variable beat_cv_;
  std::thread heartbeat_;
};

}  // namespace oad2d::train
