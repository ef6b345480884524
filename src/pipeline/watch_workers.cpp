// The shared workers of `watch` (watch_run.hpp): the judge thread and the clip writer.
#include <spdlog/spdlog.h>

#include "oad2d/pipeline/watch_run.hpp"

namespace oad2d::pipeline::watch_detail {

JudgeWorker::JudgeWorker(const detect::Detector& detector, const BackEndParams& params)
    : detector_(detector), params_(params) {
  thread_ = std::thread([this] { loop(); });
}

JudgeWorker::~JudgeWorker() { finish(); }

void JudgeWorker::submit(JudgeJob job) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (job.final) {
    windows_.erase({job.camera, job.track.id});  // the whole track supersedes its window
    finals_.push_back(std::move(job));
  } else {
    auto key = std::make_pair(job.camera, job.track.id);
    if (windows_.count(key)) ++replaced_;
    windows_[key] = std::move(job);
  }
  cv_.notify_one();
}

void JudgeWorker::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    cv_.notify_one();
  }
  if (thread_.joinable()) thread_.join();
}

void JudgeWorker::loop() {
  for (;;) {
    std::vector<JudgeJob> round;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return !finals_.empty() || !windows_.empty() || done_; });
      if (finals_.empty() && windows_.empty()) return;
      for (auto& j : finals_) round.push_back(std::move(j));
      finals_.clear();
      for (auto& [key, j] : windows_) round.push_back(std::move(j));
      windows_.clear();
    }
    run_round(round);
  }
}

// The jobs of one camera share an image size: judged together (one describer batch), as
// analyze judges the tracks that close together.
void JudgeWorker::run_round(std::vector<JudgeJob>& round) {
  std::map<CameraRun*, std::vector<JudgeJob*>> by_camera;
  for (auto& j : round) by_camera[j.camera].push_back(&j);
  for (auto& [camera, jobs] : by_camera) {
    std::vector<PersonJob> people;
    for (JudgeJob* j : jobs) people.push_back({&j->track, &j->thumbnails});
    std::vector<PersonResult> results;
    try {
      results = analyze_people(people, jobs.front()->image_size, detector_, params_);
    } catch (const std::exception& e) {
      spdlog::error("watch {}: judging {} people failed: {}", camera->name(), jobs.size(), e.what());
      continue;
    }
    for (std::size_t k = 0; k < jobs.size(); ++k) camera->on_result(*jobs[k], results[k]);
  }
}

ClipWorker::ClipWorker() : queue_(64) {
  thread_ = std::thread([this] {
    std::function<void()> task;
    while (queue_.pop(task)) {
      try {
        task();
      } catch (const std::exception& e) {
        spdlog::error("watch: writing a clip failed: {}", e.what());
      }
    }
  });
}

ClipWorker::~ClipWorker() { finish(); }

void ClipWorker::submit(std::function<void()> task) { queue_.push(std::move(task)); }

void ClipWorker::finish() {
  queue_.close();
  if (thread_.joinable()) thread_.join();
}

void WatchShared::publish(const alerts::AlertEvent& e) {
  for (auto& sink : sinks) sink->publish(e);
}

void WatchShared::camera_state(const std::string& camera, const std::string& state) {
  for (auto& sink : sinks) sink->camera_state(camera, state);
}

}  // namespace oad2d::pipeline::watch_detail
