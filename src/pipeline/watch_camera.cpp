// One camera of `watch` (watch_run.hpp): read → flow + pose → tracks → window / final jobs,
// and what the judge's results do: events, alerts, snapshots, clips.
#include <cmath>
#include <filesystem>

#include <spdlog/spdlog.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/pipeline/watch_run.hpp"
#include "oad2d/vision/pose_stream.hpp"

namespace oad2d::pipeline::watch_detail {
namespace fs = std::filesystem;

namespace {


// Frames for max_queue_s seconds at `fps` (30 frames/s until the stream says its rate). A file
// read as fast as possible needs only a few: its reader waits instead.
std::size_t queue_capacity(const WatchOptions& o, bool bounded_by_time, double fps) {
  return bounded_by_time ? static_cast<std::size_t>(std::max(2.0, o.max_queue_s * (fps > 0 ? fps : 30.0))) : 8;
}

// Trimming a person's track erases from the front of a vector: done a few seconds at a time,
// not a frame at a time.
constexpr double kTrimChunkS = 5.0;

}  // namespace

CameraRun::CameraRun(WatchShared& shared, CameraConfig config)
    : shared_(shared),
      config_(config),
      source_(config, shared.options.analyze.pose.reader, shared.options.reconnect,
              [this](const std::string& state, const std::string& error) {
                if (!error.empty()) {
                  spdlog::warn("watch {}: {} ({})", config_.name, error, state);
                  errors_total_->add(1);
                } else {
                  spdlog::info("watch {}: {}", config_.name, state);
                }
                online_gauge_->set(state == "online" ? 1 : 0);
                if (state == "reconnecting") reconnects_total_->add(1);
                nlohmann::ordered_json line = {{"type", "camera"}, {"camera", config_.name}, {"state", state},
                                               {"error", error}, {"time", alerts::iso8601_utc(alerts::unix_now())}};
                shared_.log->write_line(alerts::json_text(line));
                shared_.camera_state(config_.name, state);
              }),
      book_(shared.options.analyze.close_after_s, shared.options.analyze.thumbnails),
      events_(shared.options.events),
      media_(shared.options.media, shared.options.privacy),
      frames_(queue_capacity(shared.options, skips_when_behind(), 0)) {
  const alerts::Labels l = {{"camera", config_.name}};
  auto& m = shared_.metrics;
  frames_total_ = &m.counter("oad2d_frames_total", "Frames processed", l);
  dropped_total_ = &m.counter("oad2d_frames_dropped_total", "Frames skipped because processing fell behind real time", l);
  fps_gauge_ = &m.gauge("oad2d_frames_per_second", "Frames processed per second, last 2 s", l);
  people_gauge_ = &m.gauge("oad2d_people", "People tracked now", l);
  open_gauge_ = &m.gauge("oad2d_open_events", "Abnormal events open now", l);
  alerts_total_ = &m.counter("oad2d_alerts_total", "Alerts raised (events opened)", l);
  judgements_total_ = &m.counter("oad2d_judgements_total", "Verdicts on people (windows in view and closed tracks)", l);
  latency_sum_ = &m.counter("oad2d_verdict_latency_seconds_sum", "Frame arrival to verdict, seconds, summed", l);
  latency_count_ = &m.counter("oad2d_verdict_latency_seconds_count", "Verdicts timed", l);
  latency_last_ = &m.gauge("oad2d_verdict_latency_seconds_last", "Frame arrival to verdict of the last verdict, seconds", l);
  latency_max_ = &m.gauge("oad2d_verdict_latency_seconds_max", "Longest frame arrival to verdict so far, seconds", l);
  online_gauge_ = &m.gauge("oad2d_camera_online", "1 while the camera delivers frames", l);
  reconnects_total_ = &m.counter("oad2d_stream_reconnects_total", "Times the stream was lost and reopened", l);
  frame_errors_total_ = &m.counter("oad2d_frame_errors_total", "Frames skipped because processing them failed", l);
  errors_total_ = &m.counter("oad2d_stream_errors_total", "Stream failures reported (open, read, timeout)", l);
  stream_ = std::make_unique<vision::PoseStream>(shared_.options.analyze.pose);
  flow_ = std::make_unique<vision::FlowAhead>(shared_.options.analyze.pose);
}

CameraRun::~CameraRun() {
  request_stop();
  join();
}

void CameraRun::start() {
  reader_ = std::thread([this] { read_loop(); });
  processor_ = std::thread([this] { process_loop(); });
}

void CameraRun::request_stop(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(end_mutex_);
    end_reason_ = reason;
  }
  source_.stop();
  frames_.cancel();
}

void CameraRun::join() {
  if (reader_.joinable()) reader_.join();
  if (processor_.joinable()) processor_.join();
}

void CameraRun::read_loop() {
  const bool drop = skips_when_behind();
  SourceFrame f;
  bool sized = false;
  while (source_.next(f)) {
    if (!sized && source_.fps() > 0) {
      frames_.set_capacity(queue_capacity(shared_.options, drop, source_.fps()));
      sized = true;
    }
    if (drop) {
      dropped_total_->add(static_cast<double>(frames_.push_drop_oldest(std::move(f))));
    } else if (!frames_.push(std::move(f))) {
      break;
    }
    f = SourceFrame{};
  }
  frames_.close();
}

// A frame that fails (a decoder or model error on odd input) is reported and skipped: one bad
// frame must not end the watching of a camera.
void CameraRun::process_loop() {
  SourceFrame f;
  double newest_s = 0, arrival_s = 0;
  std::int64_t failures = 0;
  while (frames_.pop(f)) {
    newest_s = f.frame.timestamp;
    arrival_s = f.arrival_s;
    try {
      process_frame(f);
    } catch (const std::exception& e) {
      frame_errors_total_->add(1);
      if (failures++ % 100 == 0)  // the first of every hundred: the log stays readable
        spdlog::error("watch {}: frame {} skipped: {}", config_.name, f.frame.index, e.what());
    }
  }
  std::string reason;
  {
    std::lock_guard<std::mutex> lock(end_mutex_);
    reason = end_reason_;
  }
  submit_closed(book_.close_all(), newest_s, arrival_s, reason);
  finished_ = true;
}

void CameraRun::process_frame(SourceFrame& f) {
  if (image_size_ != f.frame.size()) {
    if (!image_size_.empty()) {  // a reconnect brought another resolution: start the front end afresh
      submit_closed(book_.close_all(), f.frame.timestamp, f.arrival_s, "person lost");
      stream_ = std::make_unique<vision::PoseStream>(shared_.options.analyze.pose);
      flow_ = std::make_unique<vision::FlowAhead>(shared_.options.analyze.pose);
    }
    image_size_ = f.frame.size();
  } else if (f.connection != connection_) {  // a reconnect: no optical flow across the gap
    flow_ = std::make_unique<vision::FlowAhead>(shared_.options.analyze.pose);
  }
  connection_ = f.connection;
  check_clips(f.frame.timestamp, false);  // before this frame pushes old ones out of the media
  double flow_seconds = 0;
  vision::FlowField flow = flow_->next(f.frame, flow_seconds);
  const vision::PoseFrameResult r = stream_->push(f.frame, std::move(flow), flow_seconds);
  media_.push(f.frame, r.people);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    arrivals_.push_back({r.time_s, f.arrival_s});
    while (!arrivals_.empty() && r.time_s - arrivals_.front().time_s > shared_.options.media.keep_s) arrivals_.pop_front();
    people_ = static_cast<int>(r.people.size());
  }
  submit_closed(book_.add(r, f.frame), r.time_s, f.arrival_s, "person lost");
  const double keep_from = r.time_s - shared_.options.judge.keep_s;
  for (PersonBuffer* p : book_.open())
    if (p->track().first_s() < keep_from - kTrimChunkS) p->trim_before(keep_from);
  schedule_windows(r.time_s, f.arrival_s);
  frames_total_->add(1);
  people_gauge_->set(static_cast<double>(r.people.size()));
  update_rate(f.arrival_s);
}

void CameraRun::update_rate(double arrival_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (rate_t0_ < 0) rate_t0_ = arrival_s;
  ++rate_frames_;
  if (arrival_s - rate_t0_ >= 2.0) {
    fps_ = rate_frames_ / (arrival_s - rate_t0_);
    fps_gauge_->set(fps_);
    rate_t0_ = arrival_s;
    rate_frames_ = 0;
  }
}

void CameraRun::submit_closed(std::vector<std::unique_ptr<PersonBuffer>> closed, double newest_s, double arrival_s,
                              const std::string& reason) {
  for (auto& buffer : closed) {
    JudgeJob job;
    job.final = true;
    job.close_reason = reason;
    job.camera = this;
    job.image_size = image_size_;
    job.newest_s = newest_s;
    job.newest_arrival_s = arrival_s;
    job.track = buffer->track();
    job.thumbnails = buffer->thumbnails();
    last_judged_.erase(buffer->id());
    shared_.judge->submit(std::move(job));
  }
}

void CameraRun::schedule_windows(double newest_s, double arrival_s) {
  const StreamJudgeParams& p = shared_.options.judge;
  const double min_s = shared_.options.analyze.back_end.gate.min_person_s;
  for (PersonBuffer* person : book_.open()) {
    const vision::PersonTrack& track = person->track();
    if (track.duration_s() < min_s || track.last_s() < newest_s) continue;  // too short, or not in this frame
    auto last = last_judged_.find(person->id());
    if (last != last_judged_.end() && newest_s - last->second < p.every_s) continue;
    std::optional<double> since;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      since = events_.open_since(person->id());
    }
    JudgeJob job;
    job.camera = this;
    job.image_size = image_size_;
    job.newest_s = newest_s;
    job.newest_arrival_s = arrival_s;
    job.track = track_since(track, judge_window_start(newest_s, since, p));
    last_judged_[person->id()] = newest_s;
    shared_.judge->submit(std::move(job));
  }
}

}  // namespace oad2d::pipeline::watch_detail
