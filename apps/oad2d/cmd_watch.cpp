// oad2d watch SOURCE... [--config cameras.(json|yaml)] --out DIR [alert and pipeline options]
//
// Live monitoring (src/pipeline/watch.hpp, docs/watch.md): people judged while in view, alerts
// as JSON lines (stdout + DIR/events.jsonl), webhook and MQTT, /health /metrics and a status
// page. Runs until the sources (files) end, --duration passes, or SIGINT / SIGTERM, which
// close the open events and flush the sinks before the exit (code 0).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "analyze_flags.hpp"
#include "commands.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/pipeline/watch.hpp"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler stores into it");
// The first SIGINT / SIGTERM stops cleanly (events closed, sinks flushed); a second one ends the
// process at once, for an operator who will not wait.
void on_stop_signal(int) {
  if (g_stop.exchange(true)) _exit(130);
}

struct WatchArgs {
  std::vector<std::string> sources, webhook_headers;
  std::string config, out, privacy = "full", webhook, webhook_ca, mqtt, mqtt_prefix = "oad2d", mqtt_user,
                           mqtt_password, http_bind = "127.0.0.1";
  bool realtime = false, no_http = false, no_discovery = false, quiet_events = false, log_verdicts = false;
  int http_port = 8787;
  double webhook_timeout = 5, duration = 0;
  int webhook_retries = 4;
  oad2d::pipeline::WatchOptions o;
  oad2d::cli::AnalyzeArgs pipeline;
};

oad2d::alerts::WebhookOptions webhook_options(const WatchArgs& a) {
  oad2d::alerts::WebhookOptions w;
  w.url = a.webhook;
  w.read_timeout_s = a.webhook_timeout;
  w.max_retries = a.webhook_retries;
  w.ca_file = a.webhook_ca;
  for (const auto& h : a.webhook_headers) {
    const auto colon = h.find(':');
    if (colon == std::string::npos || colon == 0) throw oad2d::UsageError("--webhook-header must be 'Name: value', not '" + h + "'");
    std::string value = h.substr(colon + 1);
    value.erase(0, value.find_first_not_of(' '));
    w.headers.emplace_back(h.substr(0, colon), value);
  }
  return w;
}

oad2d::alerts::MqttOptions mqtt_options(const WatchArgs& a) {
  oad2d::alerts::MqttOptions m;
  const auto colon = a.mqtt.rfind(':');
  m.host = a.mqtt.substr(0, colon);
  if (colon != std::string::npos) {
    try {
      m.port = std::stoi(a.mqtt.substr(colon + 1));
    } catch (const std::exception&) {
      throw oad2d::UsageError("--mqtt must be HOST[:PORT], not '" + a.mqtt + "'");
    }
  }
  m.topic_prefix = a.mqtt_prefix;
  m.username = a.mqtt_user;
  m.password = a.mqtt_password;
  m.discovery = !a.no_discovery;
  return m;
}

void run_watch_command(WatchArgs& a) {
  oad2d::pipeline::WatchOptions o = a.o;
  if (!a.config.empty()) o.cameras = oad2d::pipeline::read_camera_config(a.config);
  for (auto& c : oad2d::pipeline::cameras_from_sources(a.sources, a.realtime)) {
    c.name = "cam" + std::to_string(o.cameras.size());
    o.cameras.push_back(c);
  }
  o.analyze = oad2d::cli::analyze_options(a.pipeline);
  o.analyze.pose.progress = false;
  o.out_dir = a.out;
  o.privacy = oad2d::pipeline::parse_privacy(a.privacy);
  o.events_to_stdout = !a.quiet_events;
  o.log_verdicts = a.log_verdicts;
  o.http_port = a.no_http ? -1 : a.http_port;
  o.http_bind = a.http_bind;
  o.duration_s = a.duration;
  if (!a.webhook.empty()) o.webhook = webhook_options(a);
  if (!a.mqtt.empty()) o.mqtt = mqtt_options(a);

  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sa.sa_flags = SA_RESTART;  // a write interrupted by the signal resumes instead of failing
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // A closed stdout (watch ... | head) or a peer gone must be an error to handle, not a kill.
  signal(SIGPIPE, SIG_IGN);
  const oad2d::pipeline::WatchSummary s = oad2d::pipeline::run_watch(o, g_stop);
  for (const auto& c : s.cameras)
    spdlog::info("watch {}: {} frames, {} skipped, {} reconnects, {} verdicts, {} alerts ({})", c.name, c.frames,
                 c.dropped, c.reconnects, c.judgements, c.alerts, c.state);
  spdlog::info("watch: stopped ({}) after {:.1f} s, {} alerts → {}/events.jsonl", s.stop_reason, s.seconds, s.alerts,
               a.out);
  if (!s.input_errors.empty()) {
    std::string all;
    for (const auto& e : s.input_errors) all += (all.empty() ? "" : "; ") + e;
    throw oad2d::InputError(all);
  }
}

void add_alert_flags(CLI::App* cmd, WatchArgs& a) {
  cmd->add_option("--webhook", a.webhook, "POST every alert as JSON to this http(s) URL");
  cmd->add_option("--webhook-header", a.webhook_headers, "Extra header 'Name: value' (repeatable)");
  cmd->add_option("--webhook-timeout", a.webhook_timeout, "Seconds to wait for the receiver")->capture_default_str();
  cmd->add_option("--webhook-retries", a.webhook_retries, "Retries after a failed POST")->capture_default_str();
  cmd->add_option("--webhook-ca", a.webhook_ca, "CA bundle for https (default: the system's)");
  cmd->add_option("--mqtt", a.mqtt, "MQTT broker HOST[:PORT] (Home Assistant discovery on)");
  cmd->add_option("--mqtt-prefix", a.mqtt_prefix, "Topic prefix")->capture_default_str();
  cmd->add_option("--mqtt-user", a.mqtt_user, "MQTT user name");
  cmd->add_option("--mqtt-password", a.mqtt_password, "MQTT password");
  cmd->add_flag("--no-discovery", a.no_discovery, "No Home Assistant discovery configs");
  cmd->add_option("--http-port", a.http_port, "Port of /health, /metrics and the status page (0: any)")
      ->capture_default_str();
  cmd->add_option("--http-bind", a.http_bind, "Address the HTTP endpoints listen on")->capture_default_str();
  cmd->add_flag("--no-http", a.no_http, "No HTTP endpoints");
  cmd->add_flag("--quiet-events", a.quiet_events, "Events to the event log only, not stdout");
  cmd->add_flag("--log-verdicts", a.log_verdicts, "A 'verdict' line in the event log for every in-view verdict");
}

void add_stream_flags(CLI::App* cmd, WatchArgs& a) {
  auto& o = a.o;
  cmd->add_flag("--realtime", a.realtime, "Play files at their own rate (live sources always are)");
  cmd->add_option("--judge-every", o.judge.every_s, "Judge each person in view every this many seconds")
      ->capture_default_str();
  cmd->add_option("--judge-window", o.judge.window_s, "Seconds of motion each in-view verdict reads")->capture_default_str();
  cmd->add_option("--max-window", o.judge.max_window_s, "Longest window while an event is open, seconds")
      ->capture_default_str();
  cmd->add_option("--keep", o.judge.keep_s, "Seconds of a person's track kept (their final verdict reads these)")
      ->capture_default_str();
  cmd->add_option("--close-normal", o.events.close_normal_s, "Seconds normal (and upright) that close an event")
      ->capture_default_str();
  cmd->add_option("--confirm", o.events.confirmations,
                  "Abnormal verdicts in a row that raise an alert (a fall the motion shows: at once)")
      ->capture_default_str();
  cmd->add_option("--clip-before", o.media.clip_before_s, "Seconds of clip before the event")->capture_default_str();
  cmd->add_option("--clip-after", o.media.clip_after_s, "Seconds of clip after the event")->capture_default_str();
  cmd->add_option("--privacy", a.privacy, "What snapshots and clips show: full | skeleton (no camera pixels)")
      ->capture_default_str();
  cmd->add_option("--max-queue", o.max_queue_s, "Seconds of frames waiting before the oldest is skipped")
      ->capture_default_str();
  cmd->add_option("--read-timeout", o.reconnect.read_timeout_s, "A live stream silent this long is reopened, seconds")
      ->capture_default_str();
  cmd->add_option("--reconnect-max", o.reconnect.max_s, "Longest wait between reconnection attempts, seconds")
      ->capture_default_str();
  cmd->add_option("--duration", a.duration, "Stop after this many seconds (0: run until the sources end or a signal)")
      ->capture_default_str();
}

void add_watch(CLI::App& app) {
  auto a = std::make_shared<WatchArgs>();
  auto* cmd = app.add_subcommand("watch", "Live cameras and streams → alerts within seconds (JSON lines, webhook, "
                                          "MQTT), /health, /metrics and a status page");
  cmd->add_option("sources", a->sources, "Files, rtsp:// http(s):// udp:// rtp:// URLs or /dev/videoN (cam0, cam1, ...)");
  cmd->add_option("--config", a->config, "Cameras from a JSON or YAML file: {cameras: [{name, source, realtime}]}");
  cmd->add_option("--out", a->out, "Folder of events.jsonl and the events' snapshots and clips")->required();
  add_stream_flags(cmd, *a);
  add_alert_flags(cmd, *a);
  oad2d::cli::add_analyze_flags(cmd, a->pipeline);
  cmd->callback([a] { run_watch_command(*a); });
}

}  // namespace

OAD2D_REGISTER_COMMAND(watch, add_watch)
