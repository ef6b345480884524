#pragma once
// The parts of run_watch (watch.hpp) and how they hold together; private to src/pipeline.
//   WatchShared   what every camera shares: models, params, sinks, metrics, the judge and
//                 clip workers, the output folder
//   JudgeWorker   one thread judging the window and final jobs of every camera
//   ClipWorker    one thread writing the clips of alerts
//   CameraRun     one camera: its reader and processor threads, tracks, events and media
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "oad2d/alerts/event_log.hpp"
#include "oad2d/alerts/metrics.hpp"
#include "oad2d/alerts/ops_server.hpp"
#include "oad2d/core/bounded_queue.hpp"
#include "oad2d/pipeline/track_book.hpp"
#include "oad2d/pipeline/watch.hpp"
#include "oad2d/trajectory/trajectory.hpp"

namespace oad2d::pipeline::watch_detail {

class CameraRun;

struct JudgeJob {
  bool final = false;            // the whole closed track (analyze's judgement) vs a window in view
  std::string close_reason = "person lost";  // final jobs: why the track closed ("stream ended", "shutdown")
  CameraRun* camera = nullptr;
  cv::Size image_size;
  double newest_s = 0;           // stream time of the newest frame in the job
  double newest_arrival_s = 0;   // when that frame was read (steady_seconds)
  vision::PersonTrack track;
  std::vector<ReportThumbnail> thumbnails;
};

class JudgeWorker {
 public:
  JudgeWorker(const detect::Detector& detector, const BackEndParams& params);
  ~JudgeWorker();
  // Window jobs of a person replace their job still waiting (the newer window holds it): a
  // machine that falls behind judges less often, it never queues without bound.
  void submit(JudgeJob job);
  // Judges what is waiting (the window jobs too, unless drop_windows: a stop need not wait for
  // verdicts nobody will act on), then stops.
  void finish(bool drop_windows = false);
  std::int64_t replaced() const { return replaced_.load(); }

 private:
  void loop();
  void run_round(std::vector<JudgeJob>& round);
  void judge_alone(JudgeJob& job);
  void deliver(const JudgeJob& job, const PersonResult& result);
  static constexpr std::size_t kMaxJobsPerRound = 16;  // as analyze's BackEndWorker
  const detect::Detector& detector_;
  BackEndParams params_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<JudgeJob> finals_;
  std::map<std::pair<CameraRun*, int>, JudgeJob> windows_;
  bool done_ = false;
  std::atomic<std::int64_t> replaced_{0};
  std::thread thread_;
};

class ClipWorker {
 public:
  ClipWorker();
  ~ClipWorker();
  void submit(std::function<void()> task);
  void finish();

 private:
  BoundedQueue<std::function<void()>> queue_;
  std::thread thread_;
};

struct WatchShared {
  const WatchOptions& options;
  alerts::Metrics metrics;
  std::vector<std::unique_ptr<alerts::AlertSink>> sinks;
  alerts::EventLog* log = nullptr;   // sinks[0]
  std::unique_ptr<JudgeWorker> judge;
  std::unique_ptr<ClipWorker> clips;
  std::string run_stamp;             // UTC, compact: event ids stay unique across restarts
  double wall_origin = 0, steady_origin = 0;  // to turn steady seconds into wall clock

  explicit WatchShared(const WatchOptions& o) : options(o) {}
  void publish(const alerts::AlertEvent& e);
  void camera_state(const std::string& camera, const std::string& state);
  double wall_of_steady(double steady_s) const { return wall_origin + (steady_s - steady_origin); }
};

class CameraRun {
 public:
  CameraRun(WatchShared& shared, CameraConfig config);
  ~CameraRun();
  void start();
  // Stops reading; the open tracks are judged with `reason` as their close reason.
  void request_stop(const std::string& reason = "shutdown");
  void join();
  bool finished() const { return finished_.load(); }
  // The judge thread's result of one of this camera's jobs.
  void on_result(const JudgeJob& job, const PersonResult& result);
  void close_events(const std::string& reason);
  void flush_clips();
  alerts::CameraView view() const;
  WatchCameraSummary summary() const;
  const std::string& name() const { return config_.name; }

 private:
  struct PendingClip {
    alerts::AlertEvent alert;
    double t0 = 0, t1 = 0;
  };
  struct Arrival {
    double time_s, arrival_s;
  };
  // Live sources and realtime files skip the oldest frame when behind; other files wait.
  bool skips_when_behind() const { return source_.live() || config_.realtime; }
  void read_loop();
  void process_loop();
  void process_frame(SourceFrame& f);
  void submit_closed(std::vector<std::unique_ptr<PersonBuffer>> closed, double newest_s, double arrival_s,
                     const std::string& reason);
  void schedule_windows(double newest_s, double arrival_s);
  void check_clips(double now_s, bool all);
  void apply(const std::vector<EventAction>& actions, const JudgeJob& job);
  alerts::AlertEvent event_message(const std::string& kind, const EventAction& a) const;
  void raise_alert(const EventAction& a, const JudgeJob& job);
  void publish_closed(const EventAction& a);
  void remember(const alerts::AlertEvent& e);
  double arrival_of(double time_s, double fallback) const;
  void write_person_line(const PersonResult& r, const JudgeJob& job);
  void write_verdict_line(const Judgement& j, const JudgeJob& job);
  void update_rate(double arrival_s);

  WatchShared& shared_;
  CameraConfig config_;
  CameraSource source_;
  std::unique_ptr<vision::PoseStream> stream_;
  std::unique_ptr<vision::FlowAhead> flow_;
  TrackBook book_;
  WatchEvents events_;
  EventMedia media_;
  BoundedQueue<SourceFrame> frames_;
  std::thread reader_, processor_;
  std::atomic<bool> finished_{false};
  std::mutex end_mutex_;
  std::string end_reason_ = "stream ended";  // the close reason of the tracks still open at the end
  int connection_ = 0;                         // the source connection of the last frame
  cv::Size image_size_;
  std::map<int, double> last_judged_;        // person → stream time of their last window job
  mutable std::mutex mutex_;                  // events_, pending_, recent_, arrivals_, counters below
  std::vector<PendingClip> pending_;
  std::deque<alerts::AlertEvent> recent_;
  std::deque<Arrival> arrivals_;
  int people_ = 0;
  double fps_ = 0, rate_t0_ = -1;
  std::int64_t rate_frames_ = 0;
  alerts::Metric *frames_total_, *dropped_total_, *fps_gauge_, *people_gauge_, *open_gauge_, *alerts_total_,
      *judgements_total_, *latency_sum_, *latency_count_, *latency_last_, *latency_max_, *online_gauge_, *reconnects_total_,
      *errors_total_, *frame_errors_total_;
};

}  // namespace oad2d::pipeline::watch_detail
