#pragma once
// `oad2d watch SOURCE...`: live monitoring. Each camera's people are judged while they are in
// view, and an abnormal event raises an alert within seconds (docs/watch.md).
//
//   per camera   reader thread: CameraSource (file | stream, reconnects) ─► a bounded queue
//                (live: the oldest frame is skipped when the machine falls behind, counted)
//                processor thread: optical flow + PoseStream (as analyze) ─► TrackBook ─►
//                EventMedia (recent frames, skeletons drawn) and, every judge.every_s, a
//                window job per person in view; a closed track ─► a final job (whole track)
//   shared       judge thread: jobs of every camera through the back end of analyze
//                (analyze_people; the models loaded once) ─► judgements ─► WatchEvents ─►
//                alerts (snapshot now, clip once its seconds after are seen) ─► sinks
//                (event log + stdout, webhook, MQTT); /health /metrics and a status page.
// The final job of a track is exactly analyze's judgement of it: a file read through watch
// gives the same per-person verdicts ("person" lines of the event log) as analyze gives
// (tested), the in-view judgements come on top.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "oad2d/alerts/mqtt_sink.hpp"
#include "oad2d/alerts/webhook_sink.hpp"
#include "oad2d/pipeline/analyze.hpp"
#include "oad2d/pipeline/camera_source.hpp"
#include "oad2d/pipeline/event_media.hpp"
#include "oad2d/pipeline/stream_judge.hpp"
#include "oad2d/pipeline/watch_events.hpp"

namespace oad2d::pipeline {

struct WatchOptions {
  std::vector<CameraConfig> cameras;
  // The front end (pose), detector, trajectory model, back end, close_after_s and thumbnails of
  // analyze; its input, out_dir, report and max_frames are not used.
  AnalyzeOptions analyze;
  StreamJudgeParams judge;
  EventParams events;
  MediaParams media;
  Privacy privacy = Privacy::Full;
  ReconnectParams reconnect;
  // Live sources and realtime files: frames waiting for the processor beyond this many seconds
  // (at the camera's rate) are skipped and counted. Files read as fast as possible skip none.
  double max_queue_s = 2.0;
  std::string out_dir;                 // events.jsonl + events/<event id>/snapshot.jpg, clip.avi
  bool events_to_stdout = true;        // the JSON lines on stdout too
  bool log_verdicts = false;           // a "verdict" line per in-view judgement (audits, tuning)
  std::optional<alerts::WebhookOptions> webhook;
  std::optional<alerts::MqttOptions> mqtt;
  int http_port = 8787;                // /health, /metrics, status page; < 0: none; 0: any free port
  std::string http_bind = "127.0.0.1";
  double duration_s = 0;               // > 0: stop after this many wall seconds
};

struct WatchCameraSummary {
  std::string name, source, state, last_error;
  std::int64_t frames = 0, dropped = 0, reconnects = 0, judgements = 0, alerts = 0;
  double verdict_latency_mean_s = 0, verdict_latency_max_s = 0;  // newest frame's arrival → its verdict
};

struct WatchSummary {
  std::vector<WatchCameraSummary> cameras;
  std::int64_t alerts = 0;
  double seconds = 0;
  int http_port = -1;                  // the bound port (−1: none)
  std::string stop_reason;             // "sources ended" | "duration" | "signal"
  // Files that could not be read at all (no frame), with the reason: the CLI exits 3 on them,
  // after the other cameras ran and everything was written.
  std::vector<std::string> input_errors;
};

// Runs until every camera is a file that ended, duration_s passed, or `stop` turns true (the
// CLI sets it on SIGINT/SIGTERM); then closes the open events, flushes the sinks and returns.
// `on_started(port)` is called once the cameras run and the HTTP server listens (tests).
WatchSummary run_watch(const WatchOptions& options, const std::atomic<bool>& stop,
                       const std::function<void(int http_port)>& on_started = {});

// Cameras from a config file (.json, .yaml/.yml): {"cameras": [{"name": ..., "source": ...,
// "realtime": bool}, ...]}. Throws InputError naming the file and the entry.
std::vector<CameraConfig> read_camera_config(const std::string& path);
// Names for sources given on the command line: cam0, cam1, ... ; checks uniqueness.
std::vector<CameraConfig> cameras_from_sources(const std::vector<std::string>& sources, bool realtime);

}  // namespace oad2d::pipeline
