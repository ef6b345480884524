// run_analyze: the streaming orchestration of `oad2d analyze` (analyze.hpp). The maths lives
// in the stages; this file only moves data between them, in three threads:
//   decode   VideoReader + each frame's backward optical flow (FlowAhead) → a bounded queue
//   front    (calling thread) PoseStream::push, PersonBuffer per track, closes lost tracks
//   back     analyze_person on each closed track, one at a time (the models are shared)
#include "oad2d/pipeline/analyze.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include <spdlog/spdlog.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/core/runtime.hpp"
#include "oad2d/language/m2t_tasks.hpp"
#include "oad2d/core/version.hpp"
#include "oad2d/pipeline/report_html.hpp"
#include "oad2d/vision/pose_stream.hpp"
#include "oad2d/vision/video_io.hpp"

namespace oad2d::pipeline {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A single-producer single-consumer queue that blocks both ways; close() ends it, fail() hands
// the producer's exception to the consumer.
template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {}
  bool push(T value) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return items_.size() < capacity_ || cancelled_; });
    if (cancelled_) return false;
    items_.push_back(std::move(value));
    not_empty_.notify_one();
    return true;
  }
  // False at the end; rethrows the producer's failure.
  bool pop(T& out) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return !items_.empty() || closed_; });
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
  void cancel() {  // the consumer gives up: unblock the producer
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
    not_full_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::deque<T> items_;
  std::mutex mutex_;
  std::condition_variable not_full_, not_empty_;
  bool closed_ = false, cancelled_ = false;
  std::exception_ptr error_;
};

// Judges closed tracks one after the other on its own thread.
class BackEndWorker {
 public:
  BackEndWorker(BackEnd backend, cv::Size image_size) : backend_(backend), image_size_(image_size) {
    thread_ = std::thread([this] { loop(); });
  }
  ~BackEndWorker() { finish(); }

  void submit(std::unique_ptr<PersonBuffer> person) {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(std::move(person));
    cv_.notify_one();
  }
  // Waits for every job; rethrows the first failure.
  std::vector<PersonMotionResult> finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
      cv_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
    if (error_) std::rethrow_exception(error_);
    return std::move(results_);
  }

 private:
  void loop() {
    for (;;) {
      std::unique_ptr<PersonBuffer> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [&] { return !jobs_.empty() || done_; });
        if (jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      if (error_) continue;  // drain after a failure
      try {
        const auto t0 = Clock::now();
        results_.push_back(analyze_person(*job, image_size_, backend_));
        spdlog::debug("analyze: person #{} judged in {:.2f} s", job->id(), seconds_since(t0));
      } catch (...) {
        error_ = std::current_exception();
      }
    }
  }

  BackEnd backend_;
  cv::Size image_size_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::unique_ptr<PersonBuffer>> jobs_;
  std::vector<PersonMotionResult> results_;
  std::exception_ptr error_;
  bool done_ = false;
};

nlohmann::ordered_json options_json(const AnalyzeOptions& o) {
  return {{"model", o.pose.model == vision::PoseModelComplexity::Lite   ? "lite"
                    : o.pose.model == vision::PoseModelComplexity::Full ? "full"
                                                                         : "heavy"},
          {"flow", o.pose.flow_enabled},
          {"detector_backend", o.detector.backend},
          {"fallback", o.detector.fallback},
          {"window_s", o.detector.window_s},
          {"stride_s", o.detector.stride_s},
          {"kinematic_check", o.detector.kinematic_check},
          {"image_cues", o.image_cues},
          {"close_after_s", o.close_after_s},
          {"max_frames", o.max_frames}};
}

std::string default_trajectory_dir() { return language::default_model_dir("trajectory"); }

}  // namespace

int default_analyze_threads() { return std::max(1, hardware_threads() - 1); }

AnalyzeSummary run_analyze(const AnalyzeOptions& options) {
  if (options.out_dir.empty()) throw UsageError("analyze: --out is required");
  if (options.close_after_s <= 0) throw UsageError("analyze: --close-after must be > 0");
  const auto t_start = Clock::now();

  // Open the input first: a file that is not a video fails before any model is loaded.
  vision::VideoReader reader(options.input, options.pose.reader);
  const cv::Size image_size = reader.size();
  const double video_fps = reader.fps();

  const detect::Detector detector = detect::Detector::load(options.detector);
  const std::string traj_dir = options.trajectory_model_dir.empty() ? default_trajectory_dir() : options.trajectory_model_dir;
  const trajectory::TrajectoryModel trajectory_model = trajectory::TrajectoryModel::load(traj_dir);
  vision::PoseStream stream(options.pose);

  BackEnd backend;
  backend.trajectory = &trajectory_model;
  backend.detector = &detector;
  backend.image_cues = options.image_cues;
  backend.min_person_s = options.min_person_s > 0 ? options.min_person_s : options.detector.min_window_s;
  BackEndWorker worker(backend, image_size);

  // ---- decode thread -------------------------------------------------------------------------
  // It also computes each frame's backward optical flow, so that the flow of frame t+1
  // overlaps the landmark models on frame t (the front end's two big costs, about 1 : 4 on a 640×480
  // clip with one person).
  struct Decoded {
    vision::Frame frame;
    vision::FlowField flow;
    double flow_seconds = 0;
  };
  BoundedQueue<Decoded> queue(4);
  std::int64_t max_frames = options.max_frames;
  std::thread decoder([&] {
    try {
      vision::FlowAhead flow_ahead(options.pose);
      vision::Frame f;
      std::int64_t n = 0;
      while ((max_frames < 0 || n < max_frames) && reader.next(f)) {
        Decoded d;
        d.flow = flow_ahead.next(f, d.flow_seconds);
        d.frame = f;
        if (!queue.push(std::move(d))) return;
        f = vision::Frame{};  // the queue holds the pixels; decode into a fresh buffer
        ++n;
      }
      queue.close();
    } catch (...) {
      queue.fail(std::current_exception());
    }
  });
  struct JoinOnExit {
    std::thread& t;
    BoundedQueue<Decoded>& q;
    ~JoinOnExit() {
      q.cancel();
      if (t.joinable()) t.join();
    }
  } join_on_exit{decoder, queue};

  // ---- front end -------------------------------------------------------------------------------
  std::int64_t total = reader.frame_count();
  if (max_frames >= 0 && (total < 0 || total > max_frames)) total = max_frames;
  ProgressBar bar("analyze", std::max<std::int64_t>(total, 0), "frames");
  if (!options.progress) bar.set_output(nullptr, false);

  std::map<int, std::unique_ptr<PersonBuffer>> open;   // tracker id → buffer
  std::map<int, double> last_seen;                      // tracker id → time last observed
  int next_result_id = 0;
  std::map<int, int> result_id_of;                      // tracker id → result id of its open buffer
  std::int64_t frames = 0;
  double last_time = 0, first_time = -1;
  int submitted = 0;
  auto close_track = [&](int tracker_id) {
    auto it = open.find(tracker_id);
    if (it == open.end()) return;
    worker.submit(std::move(it->second));
    open.erase(it);
    last_seen.erase(tracker_id);
    result_id_of.erase(tracker_id);
    ++submitted;
  };

  Decoded decoded;
  while (queue.pop(decoded)) {
    const vision::Frame& frame = decoded.frame;
    const vision::PoseFrameResult r = stream.push(frame, std::move(decoded.flow), decoded.flow_seconds);
    ++frames;
    last_time = r.time_s;
    if (first_time < 0) first_time = r.time_s;
    for (const auto& person : r.people) {
      auto it = open.find(person.id);
      if (it == open.end()) {
        // A tracker id seen again after its track was judged is a new person for us (it left
        // and came back, or the tracker reused the id): a fresh buffer with a fresh result id.
        const int rid = next_result_id++;
        it = open.emplace(person.id, std::make_unique<PersonBuffer>(rid, options.thumbnails)).first;
        result_id_of[person.id] = rid;
      }
      it->second->push(person, frame, r.flow, r.frame_index, r.time_s);
      if (person.observed) last_seen[person.id] = r.time_s;
      else if (!last_seen.count(person.id)) last_seen[person.id] = r.time_s;
    }
    std::vector<int> lost;
    for (const auto& [id, t] : last_seen)
      if (r.time_s - t > options.close_after_s) lost.push_back(id);
    for (int id : lost) close_track(id);
    bar.advance();
  }
  bar.finish();
  if (frames == 0) throw InputError(options.input + ": no frame could be decoded");
  std::vector<int> remaining;
  for (const auto& [id, buffer] : open) remaining.push_back(id);
  for (int id : remaining) close_track(id);
  const double front_seconds = seconds_since(t_start);
  std::vector<PersonMotionResult> people = worker.finish();
  std::sort(people.begin(), people.end(),
            [](const PersonMotionResult& a, const PersonMotionResult& b) { return a.json["id"] < b.json["id"]; });

  // ---- results -----------------------------------------------------------------------------------
  fs::create_directories(options.out_dir);
  AnalyzeSummary summary;
  summary.frames = frames;
  summary.people = static_cast<int>(people.size());
  for (auto& p : people) {
    if (!p.judged) continue;
    ++summary.judged;
    const std::string name = "motion_" + std::to_string(p.json["id"].get<int>()) + ".npz";
    write_person_motion((fs::path(options.out_dir) / name).string(), p);
    p.json["motion_file"] = name;
  }

  const double duration = frames > 1 && video_fps > 0 ? std::max(last_time - std::max(first_time, 0.0), 0.0) + 1.0 / video_fps
                                                      : (video_fps > 0 ? frames / video_fps : 0.0);
  std::string message;
  if (people.empty()) {
    message = "No person was found in the video.";
  } else if (summary.judged == 0) {
    message = std::to_string(people.size()) + (people.size() == 1 ? " person was" : " people were") +
              " found, but nobody was followed long enough to be judged (at least " +
              std::to_string(backend.min_person_s).substr(0, 3) + " s of steady tracking is needed).";
  } else {
    message = std::to_string(people.size()) + (people.size() == 1 ? " person" : " people") + " found, " +
              std::to_string(summary.judged) + " judged.";
  }

  nlohmann::ordered_json& result = summary.result;
  result["format"] = "oad2d-analyze";
  result["version"] = 1;
  result["oad2d_version"] = OAD2D_VERSION;
  result["video"] = {{"path", options.input},
                     {"width", image_size.width},
                     {"height", image_size.height},
                     {"fps", video_fps},
                     {"frames", frames},
                     {"duration_s", std::round(duration * 1000) / 1000},
                     {"truncated", reader.truncated()}};
  result["person_found"] = !people.empty();
  result["message"] = message;
  result["verdict"] = overall_verdict(people, message);
  result["people"] = nlohmann::ordered_json::array();
  for (const auto& p : people) result["people"].push_back(p.json);
  std::set<std::string> answered;
  for (const auto& p : people)
    if (p.judged && p.json["verdict"].contains("backend")) answered.insert(p.json["verdict"]["backend"].get<std::string>());
  result["backends"] = {{"requested", options.detector.backend},
                        {"fallback", options.detector.fallback.empty() ? nlohmann::ordered_json(nullptr)
                                                                       : nlohmann::ordered_json(options.detector.fallback)},
                        {"answered", answered.size() == 1 ? *answered.begin() : (answered.empty() ? "none" : "mixed")}};
  nlohmann::ordered_json models;
  models["pose_detector"] = fs::path(stream.detector_model()).filename().string();
  models["pose_landmarks"] = fs::path(stream.landmark_model()).filename().string();
  models["trajectory"] = traj_dir + (trajectory_model.meta().contains("model_file")
                                         ? " (crc32 " + trajectory_model.meta()["model_file"].value("crc32", nlohmann::json(0)).dump() + ")"
                                         : "");
  for (const auto& p : people)
    if (p.json.contains("models")) {
      for (const auto& [k, v] : p.json["models"].items())
        models[k] = v.is_string() ? v.get<std::string>() : v.dump();
      break;
    }
  result["models"] = models;
  summary.seconds = seconds_since(t_start);
  summary.fps = summary.seconds > 0 ? frames / summary.seconds : 0;
  result["timing"] = {{"seconds", std::round(summary.seconds * 100) / 100},
                      {"fps", std::round(summary.fps * 10) / 10},
                      {"front_end_seconds", std::round(front_seconds * 100) / 100},
                      {"model_seconds", std::round(stream.model_seconds() * 100) / 100},
                      {"flow_seconds", std::round(stream.flow_seconds() * 100) / 100},
                      {"threads", stream.threads()}};
  result["options"] = options_json(options);
  if (!options.command_line.empty()) result["options"]["command_line"] = options.command_line;
  for (auto& p : result["people"]) p.erase("models");

  if (options.report) {
    std::vector<ReportPersonMedia> media;
    for (const auto& p : people) media.push_back(p.media);
    write_report_html((fs::path(options.out_dir) / "report.html").string(), result, media);
  }
  write_file_atomic((fs::path(options.out_dir) / "result.json").string(), result.dump(2) + "\n");
  (void)submitted;
  return summary;
}

}  // namespace oad2d::pipeline
