// run_analyze: the streaming orchestration of `oad2d analyze` (analyze.hpp). The maths lives
// in the stages; this file only moves data between them, in three threads:
//   decode   VideoReader + each frame's backward optical flow (FlowAhead) → a bounded queue
//   front    (calling thread) PoseStream::push, PersonBuffer per track, closes lost tracks
//   back     analyze_person on each closed track, one at a time (the models are shared)
// run_analyze reads as the stage calls: open → stream the front end → (back end per closed
// track) → the scene's verdict → write.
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
#include "oad2d/core/bounded_queue.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/core/model_dir.hpp"
#include "oad2d/pipeline/report_html.hpp"
#include "oad2d/pipeline/result_json.hpp"
#include "oad2d/pipeline/track_book.hpp"
#include "oad2d/vision/pose_stream.hpp"
#include "oad2d/vision/video_io.hpp"

namespace oad2d::pipeline {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Judges closed tracks one after the other on its own thread.
class BackEndWorker {
 public:
  BackEndWorker(const detect::Detector& detector, const BackEndParams& params, cv::Size image_size)
      : detector_(detector), params_(params), image_size_(image_size) {
    thread_ = std::thread([this] { loop(); });
  }
  ~BackEndWorker() {
    try {
      finish();
    } catch (...) {  // already reported by the first finish()
    }
  }

  void submit(std::unique_ptr<PersonBuffer> person) {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(std::move(person));
    cv_.notify_one();
  }
  // Waits for every job; rethrows the first failure. The people in result id order.
  std::vector<PersonResult> finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
      cv_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    std::sort(results_.begin(), results_.end(), [](const PersonResult& a, const PersonResult& b) { return a.id < b.id; });
    return std::move(results_);
  }

 private:
  // Everyone waiting is judged together (analyze_people: their windows share the describer's
  // batches), up to kMaxPeoplePerRound at a time.
  static constexpr std::size_t kMaxPeoplePerRound = 16;

  void loop() {
    for (;;) {
      std::vector<std::unique_ptr<PersonBuffer>> round;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [&] { return !jobs_.empty() || done_; });
        if (jobs_.empty()) return;
        while (!jobs_.empty() && round.size() < kMaxPeoplePerRound) {
          round.push_back(std::move(jobs_.front()));
          jobs_.pop_front();
        }
      }
      if (error_) continue;  // drain after a failure
      try {
        const auto t0 = Clock::now();
        std::vector<PersonJob> people;
        for (const auto& job : round) people.push_back({&job->track(), &job->thumbnails()});
        for (auto& r : analyze_people(people, image_size_, detector_, params_)) results_.push_back(std::move(r));
        spdlog::debug("analyze: {} people judged together in {:.2f} s", round.size(), seconds_since(t0));
      } catch (...) {
        error_ = std::current_exception();
      }
    }
  }

  const detect::Detector& detector_;
  BackEndParams params_;
  cv::Size image_size_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::unique_ptr<PersonBuffer>> jobs_;
  std::vector<PersonResult> results_;
  std::exception_ptr error_;
  bool done_ = false;
};

// One decoded frame and its backward optical flow, computed ahead on the decoding thread.
struct Decoded {
  vision::Frame frame;
  vision::FlowField flow;
  double flow_seconds = 0;
};

// The decoding thread: frames and each frame's backward optical flow into `queue`, so that the
// flow of frame t+1 overlaps the landmark models on frame t (the front end's two big costs,
// about 1 : 4 on a 640×480 clip with one person).
class Decoder {
 public:
  Decoder(vision::VideoReader& reader, const vision::PoseVideoOptions& pose) : queue_(4) {
    thread_ = std::thread([this, &reader, pose] { run(reader, pose); });
  }
  ~Decoder() {
    queue_.cancel();
    if (thread_.joinable()) thread_.join();
  }
  bool next(Decoded& d) { return queue_.pop(d); }

 private:
  void run(vision::VideoReader& reader, const vision::PoseVideoOptions& pose) {
    try {
      vision::FlowAhead flow_ahead(pose);
      vision::Frame f;
      for (std::int64_t n = 0; (pose.max_frames < 0 || n < pose.max_frames) && reader.next(f); ++n) {
        Decoded d;
        d.flow = flow_ahead.next(f, d.flow_seconds);
        d.frame = std::move(f);
        if (!queue_.push(std::move(d))) return;
        f = vision::Frame{};  // the queue holds the pixels; decode into a fresh buffer
      }
      queue_.close();
    } catch (...) {
      queue_.fail(std::current_exception());
    }
  }

  BoundedQueue<Decoded> queue_;
  std::thread thread_;
};

// The front end's open tracks (TrackBook), each handed to the back end when it closes.
class OpenTracks {
 public:
  OpenTracks(BackEndWorker& worker, const AnalyzeOptions& options)
      : worker_(worker), book_(options.close_after_s, options.thumbnails) {}
  void add(const vision::PoseFrameResult& r, const vision::Frame& frame) {
    for (auto& closed : book_.add(r, frame)) worker_.submit(std::move(closed));
  }
  void close_all() {
    for (auto& closed : book_.close_all()) worker_.submit(std::move(closed));
  }

 private:
  BackEndWorker& worker_;
  TrackBook book_;
};

struct FrontEndRun {
  std::int64_t frames = 0;
  double first_time = -1, last_time = 0;
};

// Every frame through the pose stream and into the open tracks; closes all tracks at the end.
FrontEndRun run_front_end(Decoder& decoder, vision::PoseStream& stream, OpenTracks& tracks, std::int64_t total,
                          bool progress) {
  ProgressBar bar("analyze", std::max<std::int64_t>(total, 0), "frames");
  if (!progress) bar.set_output(nullptr, false);
  FrontEndRun run;
  Decoded decoded;
  while (decoder.next(decoded)) {
    const vision::PoseFrameResult r = stream.push(decoded.frame, std::move(decoded.flow), decoded.flow_seconds);
    ++run.frames;
    run.last_time = r.time_s;
    if (run.first_time < 0) run.first_time = r.time_s;
    tracks.add(r, decoded.frame);
    bar.advance();
  }
  bar.finish();
  tracks.close_all();
  return run;
}

VideoInfo video_info(const AnalyzeOptions& options, const vision::VideoReader& reader, const FrontEndRun& run) {
  VideoInfo v;
  v.path = options.pose.input;
  v.width = reader.size().width;
  v.height = reader.size().height;
  v.fps = reader.fps();
  v.frames = run.frames;
  v.duration_s = run.frames > 1 && v.fps > 0 ? std::max(run.last_time - std::max(run.first_time, 0.0), 0.0) + 1.0 / v.fps
                                             : (v.fps > 0 ? run.frames / v.fps : 0.0);
  v.truncated = reader.truncated();
  return v;
}

std::string trajectory_model_name(const std::string& dir, const trajectory::TrajectoryModel& model) {
  if (!model.meta().contains("model_file")) return dir;
  return dir + " (crc32 " + model.meta()["model_file"].value("crc32", nlohmann::json(0)).dump() + ")";
}

// motion_<id>.npz of every judged person.
void write_motion_files(AnalyzeResult& result, const AnalyzeOptions& options) {
  fs::create_directories(options.out_dir);
  for (auto& p : result.people) {
    if (!p.judged()) continue;
    p.motion_file = "motion_" + std::to_string(p.id) + ".npz";
    write_person_motion((fs::path(options.out_dir) / p.motion_file).string(), p);
  }
}

// report.html, then result.json (the file a caller waits for comes last).
void write_documents(const AnalyzeResult& result, const nlohmann::ordered_json& json, const AnalyzeOptions& options) {
  if (options.report) write_report_html((fs::path(options.out_dir) / "report.html").string(), result);
  write_file_atomic((fs::path(options.out_dir) / "result.json").string(), json.dump(2) + "\n");
}

}  // namespace

namespace {

int judged_count(const std::vector<PersonResult>& people) {
  return static_cast<int>(std::count_if(people.begin(), people.end(), [](const PersonResult& p) { return p.judged(); }));
}

}  // namespace

int AnalyzeResult::judged() const { return judged_count(people); }

std::string AnalyzeResult::answered_backend() const {
  std::set<std::string> answered;
  for (const auto& p : people)
    if (p.judged()) answered.insert(p.verdict.backend);
  return answered.size() == 1 ? *answered.begin() : (answered.empty() ? "none" : "mixed");
}

std::vector<std::pair<std::string, std::string>> AnalyzeResult::models() const {
  std::vector<std::pair<std::string, std::string>> out = {
      {"pose_detector", pose_detector_model}, {"pose_landmarks", pose_landmark_model}, {"trajectory", trajectory_model}};
  for (const auto& [k, v] : detector_models.items()) out.emplace_back(k, v.is_string() ? v.get<std::string>() : v.dump());
  return out;
}

std::string scene_message(const std::vector<PersonResult>& people, double min_person_s) {
  const int judged = judged_count(people);
  if (people.empty()) return "No person was found in the video.";
  const std::string found = std::to_string(people.size()) + (people.size() == 1 ? " person" : " people");
  if (judged == 0)
    return found + (people.size() == 1 ? " was" : " were") +
           " found, but nobody was followed long enough to be judged (at least " + std::to_string(min_person_s).substr(0, 3) +
           " s of steady tracking is needed).";
  return found + " found, " + std::to_string(judged) + " judged.";
}

AnalyzeSummary run_analyze(const AnalyzeOptions& options) {
  if (options.out_dir.empty()) throw UsageError("analyze: --out is required");
  if (options.close_after_s <= 0) throw UsageError("analyze: --close-after must be > 0");
  const auto t_start = Clock::now();

  // Open the input first: a file that is not a video fails before any model is loaded.
  vision::VideoReader reader(options.pose.input, options.pose.reader);
  const detect::Detector detector = detect::Detector::load(options.detector);
  const std::string traj_dir = options.trajectory_model_dir.empty() ? model_dir("trajectory") : options.trajectory_model_dir;
  const trajectory::TrajectoryModel trajectory_model = trajectory::TrajectoryModel::load(traj_dir);
  vision::PoseStream stream(options.pose);
  BackEndParams params = options.back_end;
  params.placement.model = &trajectory_model;
  if (!(params.gate.min_person_s > 0)) params.gate.min_person_s = options.detector.min_window_s;

  BackEndWorker worker(detector, params, reader.size());
  OpenTracks tracks(worker, options);
  FrontEndRun run;
  {
    Decoder decoder(reader, options.pose);
    std::int64_t total = reader.frame_count();
    if (options.pose.max_frames >= 0 && (total < 0 || total > options.pose.max_frames)) total = options.pose.max_frames;
    run = run_front_end(decoder, stream, tracks, total, options.pose.progress);
  }
  if (run.frames == 0) throw InputError(options.pose.input + ": no frame could be decoded");
  const double front_seconds = seconds_since(t_start);

  AnalyzeSummary summary;
  AnalyzeResult& result = summary.result;
  result.people = worker.finish();
  result.video = video_info(options, reader, run);
  result.message = scene_message(result.people, params.gate.min_person_s);
  detect::PersonVerdictRefs verdicts;
  for (const auto& p : result.people) verdicts.emplace_back(p.verdict);
  result.verdict = detect::scene_verdict(verdicts, result.message);
  result.pose_detector_model = fs::path(stream.detector_model()).filename().string();
  result.pose_landmark_model = fs::path(stream.landmark_model()).filename().string();
  result.trajectory_model = trajectory_model_name(traj_dir, trajectory_model);
  result.detector_models = detector.models();
  write_motion_files(result, options);
  result.timing.seconds = seconds_since(t_start);
  result.timing.fps = result.timing.seconds > 0 ? run.frames / result.timing.seconds : 0;
  result.timing.front_end_seconds = front_seconds;
  result.timing.model_seconds = stream.model_seconds();
  result.timing.flow_seconds = stream.flow_seconds();
  result.timing.threads = stream.threads();
  summary.json = result_json(result, options);
  write_documents(result, summary.json, options);
  return summary;
}

}  // namespace oad2d::pipeline
