// eval-videos' shared clip queue over the TCPStore (contract: store_clip_queue.hpp).
#include "oad2d/train/store_clip_queue.hpp"

#include <cstdlib>
#include <string>

#include <spdlog/spdlog.h>


namespace oad2d::train {
namespace {

std::string key(const char* what, std::size_t p) { return std::string("clips/") + what + "/" + std::to_string(p); }

}  // namespace

StoreClipQueue::StoreClipQueue(std::shared_ptr<nn::ProcessGroup> group)
    : group_(std::move(group)), lost_after_s_(group_->env().lost_after_s) {
  beat();
  heartbeat_ = std::thread([this] {
    std::unique_lock<std::mutex> lock(beat_mutex_);
    while (!beat_cv_.wait_for(lock, std::chrono::milliseconds(500), [this] { return stop_.load(); })) {
      try {
        beat();
      } catch (const std::exception& e) {
        // Rank 0 (the store) is gone: the workers' next claim reports it.
        spdlog::debug("eval-videos: heartbeat stopped: {}", e.what());
        return;
      }
    }
  });
}

StoreClipQueue::~StoreClipQueue() {
  stop_ = true;
  beat_cv_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
}

void StoreClipQueue::beat() { group_->add("alive/" + std::to_string(group_->rank()), 1); }

std::optional<std::size_t> StoreClipQueue::claim(std::size_t n) {
  const std::int64_t p = group_->add("clips/next", 1) - 1;
  if (p < 0 || static_cast<std::size_t>(p) >= n) return std::nullopt;
  group_->set(key("claimed", static_cast<std::size_t>(p)), std::to_string(group_->rank()));
  return static_cast<std::size_t>(p);
}

void StoreClipQueue::post(std::size_t position, const std::string& outcome) {
  group_->set(key("posted", position), outcome);
}

std::optional<std::string> StoreClipQueue::posted(std::size_t position) { return group_->try_get(key("posted", position)); }

bool StoreClipQueue::claimer_lost(std::size_t position) {
  const auto now = Clock::now();
  const auto older_than_limit = [&](Clock::time_point t) {
    return std::chrono::duration<double>(now - t).count() > lost_after_s_;
  };
  const auto claimed = group_->try_get(key("claimed", position));
  std::lock_guard<std::mutex> lock(mutex_);
  if (!claimed) {
    // Counted but never marked: a rank that stopped between the two, once it has been so for long.
    const auto it = unclaimed_since_.emplace(position, now).first;
    return older_than_limit(it->second);
  }
  const int r = std::atoi(claimed->c_str());
  const std::int64_t beats = group_->add("alive/" + std::to_string(r), 0);
  auto it = last_beat_.find(r);
  if (it == last_beat_.end() || it->second.first != beats) {
    last_beat_[r] = {beats, now};
    return false;
  }
  return older_than_limit(it->second.second);
}

}  // namespace oad2d::train
