// run_watch (watch.hpp): load the models once, start the sinks, the HTTP endpoints and the
// cameras, wait for the end (files ended, duration, signal), then close everything in order:
// cameras → judge → open events → clips → sinks.
#include "oad2d/pipeline/watch.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/model_dir.hpp"
#include "oad2d/core/runtime.hpp"
#include "oad2d/pipeline/watch_run.hpp"

namespace oad2d::pipeline {
namespace {

using watch_detail::CameraRun;
using watch_detail::WatchShared;

// UTC to the millisecond: event ids stay unique across restarts (a crash loop included).
std::string compact_utc_now() {
  const double now = alerts::unix_now();
  const std::time_t t = static_cast<std::time_t>(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%S", &tm);
  char ms[8];
  std::snprintf(ms, sizeof ms, "%03dZ", static_cast<int>((now - static_cast<double>(t)) * 1000) % 1000);
  return std::string(buf) + ms;
}

double resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

void check_options(const WatchOptions& o) {
  if (o.cameras.empty()) throw UsageError("watch: no camera (give SOURCE... or --config)");
  std::set<std::string> names;
  for (const auto& c : o.cameras)
    if (!names.insert(c.name).second) throw UsageError("watch: camera name '" + c.name + "' is used twice");
  if (o.out_dir.empty()) throw UsageError("watch: --out is required");
  if (!(o.judge.every_s > 0) || !(o.judge.window_s > 0) || o.judge.max_window_s < o.judge.window_s)
    throw UsageError("watch: --judge-every and --judge-window must be > 0, and --max-window ≥ --judge-window");
  if (!(o.events.close_normal_s > 0)) throw UsageError("watch: --close-normal must be > 0");
  if (o.events.confirmations < 1) throw UsageError("watch: --confirm must be ≥ 1");
  if (o.judge.keep_s < o.judge.max_window_s)
    throw UsageError("watch: --keep must be at least --max-window (" + std::to_string(o.judge.max_window_s) + " s)");
  if (!(o.reconnect.min_s > 0) || o.reconnect.max_s < o.reconnect.min_s)
    throw UsageError("watch: --reconnect-max must be ≥ " + std::to_string(o.reconnect.min_s) + " s");
  if (!(o.reconnect.read_timeout_s > 0) || !(o.reconnect.open_timeout_s > 0))
    throw UsageError("watch: --read-timeout must be > 0");
  if (o.media.clip_before_s < 0 || o.media.clip_after_s < 0)
    throw UsageError("watch: --clip-before and --clip-after must be ≥ 0");
  if (o.max_queue_s <= 0) throw UsageError("watch: --max-queue must be > 0");
  if (o.analyze.close_after_s <= 0) throw UsageError("watch: --close-after must be > 0");
}

void start_sinks(WatchShared& shared) {
  const WatchOptions& o = shared.options;
  auto log = std::make_unique<alerts::EventLog>((std::filesystem::path(o.out_dir) / "events.jsonl").string(),
                                                o.events_to_stdout ? stdout : nullptr);
  shared.log = log.get();
  shared.sinks.push_back(std::move(log));
  if (o.webhook) shared.sinks.push_back(std::make_unique<alerts::WebhookSink>(*o.webhook));
  if (o.mqtt) {
    std::vector<std::string> names;
    for (const auto& c : o.cameras) names.push_back(c.name);
    shared.sinks.push_back(std::make_unique<alerts::MqttSink>(*o.mqtt, names));
  }
}

// Sink totals and process figures into the metrics, just before they are read.
void refresh_process_metrics(WatchShared& shared) {
  for (const auto& sink : shared.sinks) {
    const alerts::SinkStats s = sink->stats();
    const alerts::Labels l = {{"sink", sink->name()}};
    shared.metrics.counter("oad2d_alerts_sent_total", "Messages the sink delivered", l).set(static_cast<double>(s.sent));
    shared.metrics.counter("oad2d_alerts_failed_total", "Messages the sink gave up on", l).set(static_cast<double>(s.failed));
    shared.metrics.counter("oad2d_alerts_dropped_total", "Messages dropped from the sink's full queue", l)
        .set(static_cast<double>(s.dropped));
    shared.metrics.gauge("oad2d_alert_queue", "Messages waiting in the sink", l).set(static_cast<double>(s.queued));
  }
  shared.metrics.gauge("oad2d_resident_memory_bytes", "Resident memory of the process").set(resident_bytes());
  shared.metrics.counter("oad2d_judgements_replaced_total", "Window jobs replaced by a newer one before they were judged")
      .set(static_cast<double>(shared.judge ? shared.judge->replaced() : 0));
}

std::unique_ptr<alerts::OpsServer> start_ops(WatchShared& shared, std::vector<std::unique_ptr<CameraRun>>& cameras) {
  if (shared.options.http_port < 0) return nullptr;
  alerts::OpsProvider provider;
  provider.cameras = [&cameras] {
    std::vector<alerts::CameraView> views;
    for (const auto& c : cameras) views.push_back(c->view());
    return views;
  };
  provider.metrics_text = [&shared] {
    refresh_process_metrics(shared);
    return shared.metrics.prometheus_text();
  };
  alerts::OpsServerOptions o;
  o.bind = shared.options.http_bind;
  o.port = shared.options.http_port;
  return std::make_unique<alerts::OpsServer>(o, provider);
}

// Blocks until the cameras are all files that ended, the duration passed, or `stop`.
std::string wait_for_end(const WatchOptions& o, const std::atomic<bool>& stop,
                         const std::vector<std::unique_ptr<CameraRun>>& cameras, double t0) {
  for (;;) {
    if (stop) return "signal";
    if (o.duration_s > 0 && steady_seconds() - t0 >= o.duration_s) return "duration";
    bool all_done = true;
    for (const auto& c : cameras) all_done = all_done && c->finished();
    if (all_done) return "sources ended";
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void write_stop_line(WatchShared& shared, const WatchSummary& s) {
  nlohmann::ordered_json line = {{"type", "stopped"}, {"reason", s.stop_reason}, {"seconds", s.seconds},
                                 {"alerts", s.alerts}, {"time", alerts::iso8601_utc(alerts::unix_now())}};
  for (const auto& c : s.cameras)
    line["cameras"][c.name] = {{"frames", c.frames}, {"dropped", c.dropped}, {"reconnects", c.reconnects},
                               {"judgements", c.judgements}, {"alerts", c.alerts}, {"state", c.state},
                               {"verdict_latency_mean_s", c.verdict_latency_mean_s},
                               {"verdict_latency_max_s", c.verdict_latency_max_s}};
  shared.log->write_line(alerts::json_text(line));
}

}  // namespace

namespace {

// The models, and the options as the cameras run them.
struct LoadedModels {
  detect::Detector detector;
  trajectory::TrajectoryModel trajectory;
};

WatchOptions effective_options(const WatchOptions& options, const trajectory::TrajectoryModel& trajectory) {
  WatchOptions e = options;
  e.analyze.back_end.placement.model = &trajectory;
  if (!(e.analyze.back_end.gate.min_person_s > 0)) e.analyze.back_end.gate.min_person_s = options.analyze.detector.min_window_s;
  // The cameras run side by side: each front end gets its share of the cores (and so holds
  // fewer copies of the pose networks, one per worker) unless --threads says otherwise.
  if (e.analyze.pose.threads <= 0)
    e.analyze.pose.threads = std::max(1, hardware_threads() / static_cast<int>(options.cameras.size()));
  // The frames kept for alerts reach back over the longest judging window and the clip around it.
  e.media.keep_s = std::max(e.media.keep_s, e.judge.max_window_s + e.media.clip_before_s + e.media.clip_after_s + 5.0);
  return e;
}

// Stops the cameras and the workers in an order that leaves no thread calling into a camera
// that is gone, also when run_watch leaves by an exception.
struct StopInOrder {
  WatchShared& shared;
  std::vector<std::unique_ptr<CameraRun>>& cameras;
  bool done = false;
  void operator()(const std::string& reason) {
    if (done) return;
    done = true;
    for (auto& c : cameras) c->request_stop(reason);
    for (auto& c : cameras) c->join();
    // After a stop nobody acts on the in-view windows still waiting; the closed tracks are judged.
    shared.judge->finish(/*drop_windows=*/reason == "shutdown");
  }
  ~StopInOrder() {
    try {
      (*this)("shutdown");
      shared.clips->finish();
    } catch (...) {  // destructors must not throw; the exception that brought us here goes on
    }
  }
};

}  // namespace

WatchSummary run_watch(const WatchOptions& options, const std::atomic<bool>& stop,
                       const std::function<void(int)>& on_started) {
  check_options(options);
  std::filesystem::create_directories(options.out_dir);
  if (options.http_port > 0) alerts::check_port_free(options.http_bind, options.http_port);  // fail before the models load
  const detect::Detector detector = detect::Detector::load(options.analyze.detector);
  const std::string traj_dir =
      options.analyze.trajectory_model_dir.empty() ? model_dir("trajectory") : options.analyze.trajectory_model_dir;
  const trajectory::TrajectoryModel trajectory_model = trajectory::TrajectoryModel::load(traj_dir);
  const WatchOptions effective = effective_options(options, trajectory_model);

  WatchShared shared(effective);
  shared.run_stamp = compact_utc_now();
  shared.wall_origin = alerts::unix_now();
  shared.steady_origin = steady_seconds();
  start_sinks(shared);
  shared.judge = std::make_unique<watch_detail::JudgeWorker>(detector, effective.analyze.back_end);
  shared.clips = std::make_unique<watch_detail::ClipWorker>();
  std::vector<std::unique_ptr<CameraRun>> cameras;
  StopInOrder stop_all{shared, cameras};
  for (const auto& c : options.cameras) cameras.push_back(std::make_unique<CameraRun>(shared, c));
  auto ops = start_ops(shared, cameras);
  WatchSummary summary;
  summary.http_port = ops ? ops->port() : -1;
  const double t0 = steady_seconds();
  for (auto& c : cameras) c->start();
  spdlog::info("watch: {} camera(s){}", cameras.size(),
               ops ? " — status on http://" + options.http_bind + ":" + std::to_string(ops->port()) + "/" : "");
  if (on_started) on_started(summary.http_port);

  summary.stop_reason = wait_for_end(options, stop, cameras, t0);
  const std::string reason = summary.stop_reason == "sources ended" ? "stream ended" : "shutdown";
  stop_all(reason);
  for (auto& c : cameras) {
    c->close_events(reason);
    c->flush_clips();
    shared.camera_state(c->name(), "offline");
  }
  shared.clips->finish();
  for (auto& c : cameras) summary.cameras.push_back(c->summary());
  for (const auto& c : summary.cameras) {
    summary.alerts += c.alerts;
    if (c.state == "failed") summary.input_errors.push_back(c.last_error);
  }
  summary.seconds = steady_seconds() - t0;
  write_stop_line(shared, summary);
  for (auto& sink : shared.sinks) sink->flush(5.0);
  if (ops) ops->stop();
  return summary;
}

}  // namespace oad2d::pipeline
