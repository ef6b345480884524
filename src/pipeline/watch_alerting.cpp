// What a camera of `watch` does with the judge's results (watch_run.hpp): person lines, event
// rules, alerts with their snapshot, clips once their seconds after are seen, closing.
#include <cctype>
#include <cmath>
#include <filesystem>

#include <spdlog/spdlog.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/pipeline/watch_run.hpp"

namespace oad2d::pipeline::watch_detail {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kRecentEvents = 20;  // per camera, on the status page

// A camera name as one folder name: anything but letters, digits, '-' and '_' becomes '_', so
// that no name ("../x", "/tmp/x", "a/b") reaches outside DIR/events or nests folders.
std::string path_segment(const std::string& name) {
  std::string out;
  for (unsigned char c : name) out += std::isalnum(c) || c == '-' || c == '_' ? static_cast<char>(c) : '_';
  return out.empty() ? "_" : out;
}

}  // namespace

void CameraRun::on_result(const JudgeJob& job, const PersonResult& result) {
  const double latency = steady_seconds() - job.newest_arrival_s;
  latency_sum_->add(latency);
  latency_count_->add(1);
  latency_last_->set(latency);
  if (latency > latency_max_->value()) latency_max_->set(latency);
  std::optional<Judgement> j = judgement_of(result, job.newest_s);
  if (result.judged()) judgements_total_->add(1);
  std::vector<EventAction> actions;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (job.final) actions = events_.person_closed(job.track.id, j, job.close_reason);
    else if (j) actions = events_.judged(*j);
    open_gauge_->set(events_.open_events());
  }
  // Files and sinks outside the lock: a slow disk or a paused stdout must not stall the
  // processor thread, which takes the same lock for every frame.
  if (job.final) write_person_line(result, job);
  else if (j && shared_.options.log_verdicts) write_verdict_line(*j, job);
  apply(actions, job);
}

// The person's verdict on their whole track, as analyze's result.json gives it.
void CameraRun::write_person_line(const PersonResult& r, const JudgeJob& job) {
  const detect::PersonVerdict& v = r.verdict;
  nlohmann::ordered_json line = {{"type", "person"},
                                 {"camera", config_.name},
                                 {"person", r.id},
                                 {"first_s", r.first_s},
                                 {"last_s", r.last_s},
                                 {"judged", r.judged()},
                                 {"label", r.judged() ? v.verdict.label : "unknown"},
                                 {"condition", v.verdict.condition},
                                 {"confidence", alerts::number_or_null(v.verdict.confidence)},
                                 {"start_s", alerts::number_or_null(v.start_s)},
                                 {"end_s", alerts::number_or_null(v.end_s)},
                                 {"event_start_s", v.event ? nlohmann::ordered_json(v.event->start_s) : nullptr},
                                 {"event_end_s", v.event ? nlohmann::ordered_json(v.event->end_s) : nullptr},
                                 {"explanation", v.verdict.explanation},
                                 {"close_reason", job.close_reason},
                                 {"time", alerts::iso8601_utc(alerts::unix_now())}};
  shared_.log->write_line(alerts::json_text(line));
}

// One in-view judgement, as the event rules saw it (--log-verdicts).
void CameraRun::write_verdict_line(const Judgement& j, const JudgeJob& job) {
  nlohmann::ordered_json line = {{"type", "verdict"},
                                 {"camera", config_.name},
                                 {"person", j.person},
                                 {"time_s", j.time_s},
                                 {"window_start_s", job.track.first_s()},
                                 {"label", j.abnormal ? "abnormal" : "normal"},
                                 {"condition", j.condition},
                                 {"confidence", alerts::number_or_null(j.confidence)},
                                 {"seen_in_motion", j.seen_in_motion},
                                 {"lying", j.lying},
                                 {"event_start_s", j.event_start_s},
                                 {"event_end_s", j.event_end_s}};
  shared_.log->write_line(alerts::json_text(line));
}

void CameraRun::apply(const std::vector<EventAction>& actions, const JudgeJob& job) {
  for (const EventAction& a : actions) {
    if (a.kind == EventAction::Kind::Open) raise_alert(a, job);
    else publish_closed(a);
  }
}

// When the frame at stream time `time_s` arrived. Before the oldest arrival kept, stream time
// is taken to pass as wall time does (true of live streams and realtime files).
double CameraRun::arrival_of(double time_s, double fallback) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (arrivals_.empty()) return fallback;
  if (time_s < arrivals_.front().time_s) return arrivals_.front().arrival_s - (arrivals_.front().time_s - time_s);
  for (const Arrival& a : arrivals_)
    if (a.time_s >= time_s) return a.arrival_s;
  return fallback;
}

// What every message of an event says: which event, whose, what, when.
alerts::AlertEvent CameraRun::event_message(const std::string& kind, const EventAction& a) const {
  const Judgement& j = a.judgement;
  alerts::AlertEvent e;
  e.kind = kind;
  e.event_id = path_segment(config_.name) + "-" + shared_.run_stamp + "-" + std::to_string(a.event_no);
  e.camera = config_.name;
  e.person_id = a.person;
  e.condition = j.condition;
  e.confidence = j.confidence;
  e.start_s = j.event_start_s;
  e.end_s = j.event_end_s;
  e.time = alerts::iso8601_utc(alerts::unix_now());
  e.explanation = j.explanation;
  e.privacy = privacy_name(shared_.options.privacy);
  return e;
}

void CameraRun::raise_alert(const EventAction& a, const JudgeJob& job) {
  const Judgement& j = a.judgement;
  alerts::AlertEvent e = event_message("alert", a);
  e.start_time = alerts::iso8601_utc(shared_.wall_of_steady(arrival_of(j.event_start_s, job.newest_arrival_s)));
  e.snapshot_jpeg = media_.snapshot(j.event_end_s);
  e.latency_s = steady_seconds() - arrival_of(j.event_end_s, job.newest_arrival_s);
  e.decided_at_s = job.newest_s;
  const fs::path dir = fs::path(shared_.options.out_dir) / "events" / e.event_id;
  if (!e.snapshot_jpeg.empty()) {
    try {
      fs::create_directories(dir);
      write_file_atomic((dir / "snapshot.jpg").string(), e.snapshot_jpeg);
      e.snapshot_file = (dir / "snapshot.jpg").string();
    } catch (const std::exception& ex) {
      spdlog::error("watch {}: snapshot of {} not written: {}", config_.name, e.event_id, ex.what());
    }
  }
  spdlog::warn("watch {}: ALERT person {} {} ({:.1f}–{:.1f} s): {}", config_.name, a.person, e.condition, e.start_s,
               e.end_s, e.explanation);
  alerts_total_->add(1);
  shared_.publish(e);
  PendingClip clip;
  clip.alert = e;
  clip.alert.snapshot_jpeg.clear();
  clip.t0 = j.event_start_s - shared_.options.media.clip_before_s;
  clip.t1 = std::max(j.event_end_s, job.newest_s) + shared_.options.media.clip_after_s;
  std::lock_guard<std::mutex> lock(mutex_);
  remember(e);
  pending_.push_back(clip);
}

void CameraRun::publish_closed(const EventAction& a) {
  alerts::AlertEvent e = event_message("closed", a);
  e.close_reason = a.reason;
  shared_.publish(e);
  std::lock_guard<std::mutex> lock(mutex_);
  remember(e);
}

void CameraRun::remember(const alerts::AlertEvent& e) {
  recent_.push_front(e);
  recent_.front().snapshot_jpeg.clear();
  while (recent_.size() > kRecentEvents) recent_.pop_back();
}

// Clips whose seconds after the event have been seen by stream time now_s (or all, at the
// end) to the clip writer.
void CameraRun::check_clips(double now_s, bool all) {
  std::vector<PendingClip> due;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (all || now_s >= it->t1) {
        due.push_back(*it);
        it = pending_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (PendingClip& clip : due) {
    shared_.clips->submit([this, clip]() mutable {
      const fs::path dir = fs::path(shared_.options.out_dir) / "events" / clip.alert.event_id;
      fs::create_directories(dir);
      const std::string path = (dir / "clip.avi").string();
      if (media_.write_clip(path, clip.t0, clip.t1) == 0) {
        spdlog::warn("watch {}: no frame kept for the clip of {} ({:.1f}–{:.1f} s)", config_.name, clip.alert.event_id,
                     clip.t0, clip.t1);
        return;
      }
      clip.alert.kind = "clip";
      clip.alert.clip_file = path;
      clip.alert.time = alerts::iso8601_utc(alerts::unix_now());
      shared_.publish(clip.alert);
      std::lock_guard<std::mutex> lock(mutex_);
      remember(clip.alert);
    });
  }
}

void CameraRun::flush_clips() { check_clips(0, true); }

void CameraRun::close_events(const std::string& reason) {
  std::vector<EventAction> actions;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    actions = events_.close_all(reason);
    open_gauge_->set(0);
  }
  for (const EventAction& a : actions) publish_closed(a);
}

alerts::CameraView CameraRun::view() const {
  alerts::CameraView v;
  v.name = config_.name;
  v.source = config_.source;
  v.state = source_.state();
  v.last_error = source_.last_error();
  v.frames = static_cast<std::int64_t>(frames_total_->value());
  v.dropped = static_cast<std::int64_t>(dropped_total_->value());
  v.last_frame_jpeg = media_.newest();
  std::lock_guard<std::mutex> lock(mutex_);
  v.fps = fps_;
  v.people = people_;
  v.open_events = events_.open_events();
  v.last_frame_age_s = arrivals_.empty() ? -1.0 : steady_seconds() - arrivals_.back().arrival_s;
  for (const auto& e : recent_) v.recent_events.push_back(alerts::alert_json(e, false));
  return v;
}

WatchCameraSummary CameraRun::summary() const {
  WatchCameraSummary s;
  s.name = config_.name;
  s.source = config_.source;
  s.state = source_.state();
  s.last_error = source_.last_error();
  s.frames = static_cast<std::int64_t>(frames_total_->value());
  s.dropped = static_cast<std::int64_t>(dropped_total_->value());
  s.reconnects = source_.reconnects();
  s.judgements = static_cast<std::int64_t>(judgements_total_->value());
  s.alerts = static_cast<std::int64_t>(alerts_total_->value());
  s.verdict_latency_mean_s = latency_count_->value() > 0 ? latency_sum_->value() / latency_count_->value() : 0;
  s.verdict_latency_max_s = latency_max_->value();
  return s;
}

}  // namespace oad2d::pipeline::watch_detail
