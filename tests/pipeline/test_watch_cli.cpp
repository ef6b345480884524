// `oad2d watch` end to end through the real CLI, with real parts on loopback: Debian's ffmpeg
// streaming a real clip as MPEG-TS over UDP in real time, a mosquitto broker, a webhook
// receiver, and (for the alert plumbing) an OpenAI-compatible LLM stub that calls every motion
// a fall. Skipped where vtest.avi, ffmpeg or mosquitto are missing (scripts/setup.sh installs
// them). A real fall clip, when OAD2D_TEST_FALL_CLIP names one, is streamed and judged by the
// embedded models. Every wait is a bounded poll; no test asserts on a duration.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "oad2d/alerts/event_log.hpp"
#include "support/loopback.hpp"
#include "support/test_support.hpp"
#include "vision/video_test_util.hpp"

namespace oad2d::test {
namespace {

namespace fs = std::filesystem;

bool have_program(const std::string& name) {
  return run_command({"sh", "-c", "command -v " + name + " >/dev/null"}).exit_code == 0;
}

#define OAD2D_REQUIRE_STREAMING()                                                         \
  if (!have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg not installed (scripts/setup.sh)";  \
  if (::access(kMosquitto, X_OK) != 0) GTEST_SKIP() << "mosquitto not installed (scripts/setup.sh)"

// Frames [first, first + count) of `video` re-encoded into an MJPEG .avi at its own rate.
std::string cut_clip(const std::string& video, const std::string& out, int first, int count) {
  cv::VideoCapture in(video);
  const double fps = in.get(cv::CAP_PROP_FPS) > 0 ? in.get(cv::CAP_PROP_FPS) : 10.0;
  cv::VideoWriter w;
  cv::Mat f;
  for (int i = 0; i < first + count && in.read(f); ++i) {
    if (i < first) continue;
    if (!w.isOpened()) w.open(out, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, f.size());
    w.write(f);
  }
  return out;
}

// A webhook receiver: every POST body to /hook, answered with `status`.
class HookReceiver {
 public:
  explicit HookReceiver(int status = 200) : status_(status) {
    http_.server().Post("/hook", [this](const httplib::Request& req, httplib::Response& res) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        bodies_.push_back(req.body);
      }
      res.status = status_;
      res.set_content("{}", "application/json");
    });
    http_.start();
  }
  std::string url() const { return http_.base() + "/hook"; }
  std::vector<nlohmann::json> of_type(const std::string& type) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<nlohmann::json> out;
    for (const auto& b : bodies_) {
      auto j = nlohmann::json::parse(b, nullptr, false);
      if (!j.is_discarded() && j.value("type", "") == type) out.push_back(j);
    }
    return out;
  }
  std::size_t posts() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return bodies_.size();
  }

 private:
  int status_;
  mutable std::mutex mutex_;
  std::vector<std::string> bodies_;
  LoopbackHttp http_;  // last: stopped first, before the members its handler uses
};

// /v1/chat/completions that answers every prompt: abnormal, falling_down.
class FallingLlm {
 public:
  FallingLlm() {
    http_.server().Post("/v1/chat/completions", [](const httplib::Request&, httplib::Response& res) {
      const std::string answer =
          R"({"label": "abnormal", "condition": "falling_down", "explanation": "the stub calls everything a fall"})";
      res.set_content(nlohmann::json{{"choices", {{{"index", 0}, {"message", {{"role", "assistant"}, {"content", answer}}}}}}}
                          .dump(),
                      "application/json");
    });
    http_.start();
  }
  std::vector<std::string> flags() const {
    return {"--backend", "llm", "--llm-url", http_.base(), "--llm-model", "stub", "--no-kinematic-check"};
  }

 private:
  LoopbackHttp http_;
};

// ffmpeg sending `clip` in a loop, in real time, as MPEG-TS to udp://127.0.0.1:port.
std::vector<std::string> ffmpeg_udp(const std::string& clip, int port) {
  return {"ffmpeg", "-nostdin", "-v", "error", "-re", "-stream_loop", "-1", "-i", clip, "-an", "-c:v", "mpeg2video",
          "-q:v", "5", "-f", "mpegts", "udp://127.0.0.1:" + std::to_string(port) + "?pkt_size=1316"};
}

std::string udp_source(int port) {
  return "udp://127.0.0.1:" + std::to_string(port) + "?overrun_nonfatal=1&fifo_size=50000";
}

// The complete lines of the event log so far.
std::vector<nlohmann::json> events(const std::string& out) {
  if (!fs::exists(out + "/events.jsonl")) return {};
  return alerts::read_event_log(out + "/events.jsonl");
}

std::vector<nlohmann::json> events_of(const std::string& out, const std::string& type, const std::string& camera = "") {
  std::vector<nlohmann::json> r;
  for (auto& e : events(out))
    if (e.value("type", "") == type && (camera.empty() || e.value("camera", "") == camera)) r.push_back(e);
  return r;
}

bool camera_was(const std::string& out, const std::string& camera, const std::string& state) {
  for (const auto& e : events_of(out, "camera", camera))
    if (e["state"] == state) return true;
  return false;
}

std::vector<std::string> watch_argv(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {cli_path(), "watch"};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

std::string http_get(int port, const std::string& path, int* status) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(10, 0);
  auto res = c.Get(path.c_str());
  *status = res ? res->status : -1;
  return res ? res->body : "";
}

int a_frames(const TempDir& tmp) {
  return nlohmann::json::parse(read_text(tmp.file("a/result.json")))["video"]["frames"].get<int>();
}

// analyze and watch --realtime on the same file, with the same extra flags: the person lines of
// watch carry analyze's verdicts.
void expect_same_person_verdicts(const std::string& clip, const TempDir& tmp, const std::vector<std::string>& flags,
                                 const std::string& expected_label) {
  std::vector<std::string> analyze = {"analyze", clip, "--out", tmp.file("a"), "--no-report", "--quiet"};
  analyze.insert(analyze.end(), flags.begin(), flags.end());
  const CommandResult a = run_cli(analyze);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  // --realtime plays the file at its rate; a queue as long as the clip skips no frame even on a
  // loaded machine, so both commands see the same frames.
  std::vector<std::string> watch = {"watch", clip, "--realtime", "--max-queue", "60", "--out", tmp.file("w"),
                                    "--no-http", "--quiet-events", "--quiet"};
  watch.insert(watch.end(), flags.begin(), flags.end());
  const CommandResult w = run_cli(watch);
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const auto result = nlohmann::json::parse(read_text(tmp.file("a/result.json")));
  const auto people = events_of(tmp.file("w"), "person");
  ASSERT_EQ(people.size(), result["people"].size());
  int judged = 0;
  for (const auto& p : result["people"]) {
    const int id = p["id"];
    const auto it = std::find_if(people.begin(), people.end(), [&](const auto& q) { return q["person"] == id; });
    ASSERT_NE(it, people.end()) << "person " << id;
    const auto& v = p["verdict"];
    // result.json leaves a field out where the person line has null (or "" for the condition).
    auto field = [&](const char* key) { return v.contains(key) ? v[key] : nlohmann::json(nullptr); };
    EXPECT_EQ((*it)["label"], v["label"]) << id;
    EXPECT_EQ((*it)["condition"].get<std::string>(), field("condition").is_null() ? "" : field("condition").get<std::string>());
    for (const char* key : {"start_s", "end_s", "event_start_s", "event_end_s"}) {
      EXPECT_EQ((*it)[key].is_null(), field(key).is_null()) << id << " " << key;
      if (!field(key).is_null() && !(*it)[key].is_null())
        EXPECT_NEAR((*it)[key].get<double>(), field(key).get<double>(), 1e-6) << id << " " << key;
    }
    EXPECT_NEAR((*it)["first_s"].get<double>(), p["first_s"].get<double>(), 1e-6) << id;
    if (v["label"] == expected_label) ++judged;
  }
  EXPECT_GT(judged, 0) << "nobody judged " << expected_label;
  const auto stopped = events_of(tmp.file("w"), "stopped");
  ASSERT_EQ(stopped.size(), 1u);
  EXPECT_EQ(stopped[0]["reason"], "sources ended");
  EXPECT_EQ(stopped[0]["cameras"]["cam0"]["dropped"], 0);
  EXPECT_EQ(stopped[0]["cameras"]["cam0"]["frames"], a_frames(tmp));
}

TEST(WatchCli, AFileGivesTheSamePersonVerdictsAsAnalyze) {
  TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  expect_same_person_verdicts(cut_clip(vtest, tmp.file("clip.avi"), 100, 80), tmp, {}, "normal");
}

TEST(WatchCli, AbnormalVerdictsAndTheirSpansAreAnalyzesToo) {
  TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  FallingLlm llm;
  expect_same_person_verdicts(cut_clip(vtest, tmp.file("clip.avi"), 100, 60), tmp, llm.flags(), "abnormal");
  EXPECT_FALSE(events_of(tmp.file("w"), "alert").empty());
}

// A stream, a broker and a webhook receiver on loopback, and watch reading the stream.
struct LiveRig {
  TempDir tmp;
  int udp_port = free_port(), mqtt_port = free_port(), http_port = free_port();
  std::unique_ptr<Broker> broker;
  std::unique_ptr<Subscriber> subscriber;
  ChildProcess ffmpeg, watch;
  std::string clip, out = tmp.file("out");

  bool start_broker() {
    broker = std::make_unique<Broker>(tmp.path(), mqtt_port, false);
    if (!broker->start()) return false;
    subscriber = std::make_unique<Subscriber>(mqtt_port);
    return subscriber->wait_ready();
  }
  bool start_stream() { return ffmpeg.start(ffmpeg_udp(clip, udp_port), tmp.file("ffmpeg.log")); }
  bool start_watch(const std::string& webhook, std::vector<std::string> extra) {
    std::vector<std::string> args = {udp_source(udp_port), "--out", out, "--http-port", std::to_string(http_port),
                                     "--webhook", webhook, "--mqtt", "127.0.0.1:" + std::to_string(mqtt_port),
                                     "--read-timeout", "2", "--reconnect-max", "1", "--quiet-events"};
    args.insert(args.end(), extra.begin(), extra.end());
    return watch.start(watch_argv(args), tmp.file("watch.log"));
  }
  std::string watch_log() const { return slurp(tmp.file("watch.log")); }
};

std::string base64_decode(const std::string& in) {
  static const std::string abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  int val = 0, bits = -8;
  for (char c : in) {
    const auto pos = abc.find(c);
    if (pos == std::string::npos) break;
    val = (val << 6) + static_cast<int>(pos);
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return out;
}

// The alert plumbing on a real stream: the stub LLM calls the walkers of vtest.avi fallen, so an
// alert must reach the webhook (with its snapshot) and MQTT, its clip must follow, a camera that
// goes dark and a stream that is killed and restarted must be reported and reconnected, and a
// SIGTERM must close the events and exit 0.
TEST(WatchCli, AStreamedClipsAlertReachesWebhookAndMqttAndSurvivesReconnects) {
  OAD2D_REQUIRE_STREAMING();
  LiveRig rig;
  OAD2D_REQUIRE_VTEST(vtest, rig.tmp.path());
  rig.clip = cut_clip(vtest, rig.tmp.file("clip.avi"), 100, 100);
  FallingLlm llm;
  HookReceiver hook;
  ASSERT_TRUE(rig.start_broker()) << rig.broker->log();
  ASSERT_TRUE(rig.start_stream());
  auto flags = llm.flags();
  flags.push_back("--log-verdicts");
  ASSERT_TRUE(rig.start_watch(hook.url(), flags));

  ASSERT_TRUE(wait_for([&] { return !hook.of_type("alert").empty(); }, 120)) << rig.watch_log();
  const auto verdicts = events_of(rig.out, "verdict", "cam0");
  ASSERT_FALSE(verdicts.empty());
  EXPECT_EQ(verdicts.front()["label"], "abnormal");
  EXPECT_LT(verdicts.front()["window_start_s"].get<double>(), verdicts.front()["time_s"].get<double>());
  const auto alert = hook.of_type("alert").front();
  EXPECT_EQ(alert["camera"], "cam0");
  EXPECT_EQ(alert["condition"], "falling_down");
  const std::string jpeg = base64_decode(alert["snapshot_jpeg_base64"].get<std::string>());
  ASSERT_GT(jpeg.size(), 100u);
  EXPECT_EQ(jpeg.substr(0, 2), "\xff\xd8");
  EXPECT_TRUE(fs::exists(alert["snapshot_file"].get<std::string>()));
  ASSERT_TRUE(rig.subscriber->wait_count("oad2d/cam0/event", 1));
  EXPECT_EQ(nlohmann::json::parse(rig.subscriber->on("oad2d/cam0/event").front().payload)["type"], "alert");
  ASSERT_TRUE(rig.subscriber->wait_count("oad2d/cam0/snapshot", 1));
  EXPECT_EQ(rig.subscriber->last("oad2d/cam0/snapshot").payload.substr(0, 2), "\xff\xd8");
  EXPECT_TRUE(rig.subscriber->wait_count("homeassistant/binary_sensor/oad2d_cam0/config", 1));
  ASSERT_TRUE(wait_for([&] { return !hook.of_type("clip").empty(); }, 60)) << rig.watch_log();
  EXPECT_TRUE(fs::exists(hook.of_type("clip").front()["clip_file"].get<std::string>()));

  int status = 0;
  EXPECT_NE(http_get(rig.http_port, "/health", &status).find("\"cam0\""), std::string::npos);
  EXPECT_EQ(status, 200);
  const std::string metrics = http_get(rig.http_port, "/metrics", &status);
  EXPECT_NE(metrics.find("oad2d_frames_total{camera=\"cam0\"}"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("oad2d_alerts_sent_total{sink=\"webhook\"}"), std::string::npos) << metrics;

  // The camera goes dark (the sender stalls): reported within the read timeout, /health says so.
  rig.ffmpeg.signal(SIGSTOP);
  ASSERT_TRUE(wait_for([&] { return camera_was(rig.out, "cam0", "reconnecting"); }, 60)) << rig.watch_log();
  http_get(rig.http_port, "/health", &status);
  EXPECT_EQ(status, 503);
  // The stream is killed and started again: watch reconnects by itself.
  rig.ffmpeg.stop(SIGKILL);
  const std::size_t states_before = events_of(rig.out, "camera", "cam0").size();
  ASSERT_TRUE(rig.start_stream());
  ASSERT_TRUE(wait_for([&] {
    const auto states = events_of(rig.out, "camera", "cam0");
    return states.size() > states_before && states.back()["state"] == "online";
  }, 90)) << rig.watch_log();

  EXPECT_EQ(rig.watch.stop(SIGTERM), 0) << rig.watch_log();
  const auto all = events(rig.out);
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.back()["type"], "stopped");
  EXPECT_EQ(all.back()["reason"], "signal");
  EXPECT_FALSE(events_of(rig.out, "closed").empty());  // the open events were closed, not dropped
}

// An everyday clip (people walking, Debian's vtest.avi) played in real time with the same sinks
// and judged by the embedded models raises nothing, though people are judged while in view.
TEST(WatchCli, AnEverydayClipInRealTimeRaisesNothing) {
  OAD2D_REQUIRE_STREAMING();
  LiveRig rig;
  OAD2D_REQUIRE_VTEST(vtest, rig.tmp.path());
  rig.clip = cut_clip(vtest, rig.tmp.file("clip.avi"), 0, 300);  // 30 s: no loop in the 25 s watched
  HookReceiver hook;
  ASSERT_TRUE(rig.start_broker()) << rig.broker->log();
  // The clip is played by watch itself in real time (--realtime), not sent over UDP: on a CI
  // machine loaded by other tests, UDP delivery lost or corrupted frames and a corrupted start
  // read as a fall (docs/watch.md, "Limits"); the stream path is tested by the alert test above.
  // A queue as long as the run: nothing is skipped, so the verdicts do not depend on the load.
  std::vector<std::string> args = {rig.clip, "--realtime", "--out", rig.out, "--http-port", std::to_string(rig.http_port),
                                   "--webhook", hook.url(), "--mqtt", "127.0.0.1:" + std::to_string(rig.mqtt_port),
                                   "--duration", "25", "--max-queue", "60", "--log-verdicts", "--quiet-events"};
  ASSERT_TRUE(rig.watch.start(watch_argv(args), rig.tmp.file("watch.log")));
  ASSERT_TRUE(rig.watch.wait_exit(120)) << rig.watch_log();
  EXPECT_EQ(rig.watch.exit_code(), 0) << rig.watch_log();
  std::string alerts_seen;  // on a failure: the alerts and the abnormal verdicts behind them
  for (const auto& e : events(rig.out))
    if (e.value("type", "") == "alert" || (e.value("type", "") == "verdict" && e["label"] == "abnormal") ||
        e.value("type", "") == "stopped")
      alerts_seen += e.dump() + "\n";
  EXPECT_EQ(hook.posts(), 0u) << alerts_seen;
  EXPECT_TRUE(events_of(rig.out, "alert").empty()) << alerts_seen;
  EXPECT_TRUE(rig.subscriber->on("oad2d/cam0/event").empty());
  const auto stopped = events_of(rig.out, "stopped");
  ASSERT_EQ(stopped.size(), 1u);
  EXPECT_GT(stopped[0]["cameras"]["cam0"]["judgements"].get<int>(), 0) << rig.watch_log();
}

// A real fall, when OAD2D_TEST_FALL_CLIP names a clip of one (the benchmark's clips,
// docs/benchmark.md), streamed in real time and judged by the embedded models: a falling_down
// alert reaches the webhook and MQTT while the stream still runs.
TEST(WatchCli, ARealStreamedFallIsAlerted) {
  OAD2D_REQUIRE_STREAMING();
  const char* fall = std::getenv("OAD2D_TEST_FALL_CLIP");
  if (fall == nullptr || !fs::exists(fall)) GTEST_SKIP() << "OAD2D_TEST_FALL_CLIP not set to a fall clip";
  LiveRig rig;
  rig.clip = fall;
  HookReceiver hook;
  ASSERT_TRUE(rig.start_broker()) << rig.broker->log();
  ASSERT_TRUE(rig.start_stream());
  ASSERT_TRUE(rig.start_watch(hook.url(), {}));
  ASSERT_TRUE(wait_for([&] { return !hook.of_type("alert").empty(); }, 120)) << rig.watch_log();
  EXPECT_EQ(hook.of_type("alert").front()["condition"], "falling_down");
  EXPECT_TRUE(rig.subscriber->wait_count("oad2d/cam0/snapshot", 1));
  EXPECT_EQ(rig.watch.stop(SIGTERM), 0);
}

// Sends random bytes to a UDP port until destroyed: a stream of garbage.
class GarbageSender {
 public:
  explicit GarbageSender(int port) {
    thread_ = std::thread([this, port] {
      const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
      const sockaddr_in to = loopback(port);
      std::mt19937 rng(7);
      char buf[1316];
      while (!stop_) {
        for (char& c : buf) c = static_cast<char>(rng());
        ::sendto(fd, buf, sizeof buf, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      ::close(fd);
    });
  }
  ~GarbageSender() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

double metric(const std::string& text, const std::string& series) {
  const auto at = text.find("\n" + series + " ");
  return at == std::string::npos ? std::nan("") : std::atof(text.c_str() + at + series.size() + 2);
}

// Cameras that cannot be read (an unreachable URL, a stream of garbage, a port where nobody
// sends) next to one that works; a webhook that answers 500 and a broker nobody runs. Each
// failure is in the log and the metrics, and the working camera is read to its end and alerts.
TEST(WatchCli, BrokenCamerasAndDeadReceiversAreReportedWhileTheOthersWork) {
  OAD2D_REQUIRE_STREAMING();
  TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  const std::string clip = cut_clip(vtest, tmp.file("clip.avi"), 100, 60);
  const int garbage_port = free_port(), silent_port = free_port(), dead_port = free_port(), http_port = free_port();
  GarbageSender garbage(garbage_port);
  FallingLlm llm;
  HookReceiver hook(500);
  const nlohmann::json config = {{"cameras",
                                  {{{"name", "good"}, {"source", clip}, {"realtime", true}},
                                   {{"name", "garbage"}, {"source", udp_source(garbage_port)}},
                                   {{"name", "silent"}, {"source", udp_source(silent_port)}},
                                   {{"name", "unreachable"}, {"source", "rtsp://127.0.0.1:" + std::to_string(dead_port) + "/x"}}}}};
  write_text(tmp.file("cameras.json"), config.dump());
  const std::string out = tmp.file("out");
  std::vector<std::string> args = {"--config", tmp.file("cameras.json"), "--out", out, "--http-port",
                                   std::to_string(http_port), "--webhook", hook.url(), "--webhook-retries", "1",
                                   "--mqtt", "127.0.0.1:" + std::to_string(dead_port), "--read-timeout", "2",
                                   "--reconnect-max", "1", "--max-queue", "60", "--quiet-events"};
  const auto flags = llm.flags();
  args.insert(args.end(), flags.begin(), flags.end());
  ChildProcess watch(watch_argv(args), tmp.file("watch.log"));
  std::string text;
  int status = 0;
  ASSERT_TRUE(wait_for([&] {
    text = http_get(http_port, "/metrics", &status);
    return metric(text, "oad2d_alerts_failed_total{sink=\"webhook\"}") >= 1 &&
           metric(text, "oad2d_stream_errors_total{camera=\"unreachable\"}") >= 1 &&
           metric(text, "oad2d_stream_errors_total{camera=\"garbage\"}") >= 1 &&
           metric(text, "oad2d_stream_errors_total{camera=\"silent\"}") >= 1 &&
           metric(text, "oad2d_alert_queue{sink=\"mqtt\"}") >= 1;
  }, 120)) << text << slurp(tmp.file("watch.log"));
  http_get(http_port, "/health", &status);
  EXPECT_EQ(status, 503);  // cameras are down
  // The good camera's file is read to its end and every frame of it processed.
  ASSERT_TRUE(wait_for([&] {
    return metric(http_get(http_port, "/metrics", &status), "oad2d_frames_total{camera=\"good\"}") >= 60;
  }, 180)) << slurp(tmp.file("watch.log"));
  EXPECT_TRUE(wait_for([&] { return camera_was(out, "good", "ended"); }, 30));
  EXPECT_EQ(watch.stop(SIGTERM), 0) << slurp(tmp.file("watch.log"));
  for (const std::string cam : {"garbage", "silent", "unreachable"}) {
    EXPECT_TRUE(camera_was(out, cam, "reconnecting")) << cam;
    EXPECT_FALSE(camera_was(out, cam, "online")) << cam;
  }
  const auto stopped = events_of(out, "stopped");
  ASSERT_EQ(stopped.size(), 1u);
  EXPECT_EQ(stopped[0]["cameras"]["good"]["frames"], 60);
  EXPECT_GE(stopped[0]["cameras"]["good"]["alerts"].get<int>(), 1);
  EXPECT_GE(hook.posts(), 2u);  // tried, and retried once
  const std::string log = slurp(tmp.file("watch.log"));
  EXPECT_NE(log.find("500"), std::string::npos) << log;
  EXPECT_NE(log.find(std::to_string(dead_port)), std::string::npos) << log;
}

TEST(WatchCli, BadArgumentsAreUsageErrors) {
  EXPECT_EQ(run_cli({"watch", "--out", "/tmp/x-none"}).exit_code, 2);  // no camera
  EXPECT_EQ(run_cli({"watch", "a.mp4", "--out", "/tmp/x-none", "--privacy", "blur"}).exit_code, 2);
  EXPECT_EQ(run_cli({"watch", "a.mp4", "--out", "/tmp/x-none", "--judge-every", "0"}).exit_code, 2);
  EXPECT_EQ(run_cli({"watch", "a.mp4", "--out", "/tmp/x-none", "--webhook", "ftp://x/y"}).exit_code, 2);
  TempDir tmp;
  write_text(tmp.file("bad.mp4"), "not a video");
  const CommandResult bad = run_cli({"watch", tmp.file("bad.mp4"), "--out", tmp.file("b"), "--no-http", "--quiet"});
  EXPECT_EQ(bad.exit_code, 3) << bad.err;
  EXPECT_NE(bad.err.find("bad.mp4"), std::string::npos) << bad.err;
  EXPECT_FALSE(alerts::read_event_log(tmp.file("b/events.jsonl")).empty());  // the log says it too
  write_text(tmp.file("c.json"), "{\"cameras\": 3}");
  const CommandResult r = run_cli({"watch", "--config", tmp.file("c.json"), "--out", tmp.file("o")});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("c.json"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace oad2d::test
