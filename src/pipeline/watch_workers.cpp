// The shared workers of `watch` (watch_run.hpp): the judge thread and the clip writer.
#include <tuple>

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

void JudgeWorker::finish(bool drop_windows) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (drop_windows) windows_.clear();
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
      // Closed tracks first (their events close), then the people in view, at most
      // kMaxJobsPerRound together as analyze does: a long round would delay every camera.
      while (!finals_.empty() && round.size() < kMaxJobsPerRound) {
        round.push_back(std::move(finals_.front()));
        finals_.pop_front();
      }
      for (auto it = windows_.begin(); it != windows_.end() && round.size() < kMaxJobsPerRound;) {
        round.push_back(std::move(it->second));
        it = windows_.erase(it);
      }
    }
    run_round(round);
  }
}

// The jobs of one camera and image size are judged together (one describer batch), as analyze
// judges the tracks that close together. When the batch fails, each job is judged alone, so
// that one bad track costs only its own verdict.
void JudgeWorker::run_round(std::vector<JudgeJob>& round) {
  std::map<std::tuple<CameraRun*, int, int>, std::vector<JudgeJob*>> groups;
  for (auto& j : round) groups[{j.camera, j.image_size.width, j.image_size.height}].push_back(&j);
  for (auto& [key, jobs] : groups) {
    std::vector<PersonJob> people;
    for (JudgeJob* j : jobs) people.push_back({&j->track, &j->thumbnails});
    std::vector<PersonResult> results;
    try {
      results = analyze_people(people, jobs.front()->image_size, detector_, params_);
    } catch (const std::exception& e) {
      spdlog::warn("watch {}: judging {} people together failed ({}); judging them one by one",
                   std::get<0>(key)->name(), jobs.size(), e.what());
      for (JudgeJob* j : jobs) judge_alone(*j);
      continue;
    }
    for (std::size_t k = 0; k < jobs.size(); ++k) deliver(*jobs[k], results[k]);
  }
}

void JudgeWorker::judge_alone(JudgeJob& job) {
  try {
    deliver(job, analyze_person(job.track, job.thumbnails, job.image_size, detector_, params_));
  } catch (const std::exception& e) {
    spdlog::error("watch {}: person {} could not be judged: {}", job.camera->name(), job.track.id, e.what());
    PersonResult failed;  // not judged: a final job still closes the person's event
    failed.id = job.track.id;
    failed.verdict = detect::person_not_judged(job.track.id, std::string("judging failed: ") + e.what());
    deliver(job, failed);
  }
}

// The camera's handling of a result must not end the judge thread (std::terminate).
void JudgeWorker::deliver(const JudgeJob& job, const PersonResult& result) {
  try {
    job.camera->on_result(job, result);
  } catch (const std::exception& e) {
    spdlog::error("watch {}: the verdict on person {} was lost: {}", job.camera->name(), job.track.id, e.what());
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
