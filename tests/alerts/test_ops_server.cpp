// The operations HTTP server (src/alerts/ops_server.hpp) over real loopback requests, its
// status page's escaping, and the page as headless Chromium renders it.
#include <httplib.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "oad2d/alerts/alert.hpp"
#include "oad2d/alerts/ops_server.hpp"
#include "oad2d/core/error.hpp"
#include "support/test_support.hpp"

namespace oad2d::alerts {
namespace {

const std::string kJpeg("\xff\xd8\xff\xe0\0\x10JFIF\0\x01\x02\0\xff\xd9", 17);  // binary, with NULs
const std::string kEvil = "<script>alert(1)</script>";

nlohmann::json event_json(const std::string& camera, int person, const std::string& time, const std::string& explanation) {
  AlertEvent e;
  e.kind = "alert";
  e.event_id = camera + "-" + std::to_string(person);
  e.camera = camera;
  e.person_id = person;
  e.condition = "falling_down";
  e.confidence = 0.87;
  e.time = time;
  e.explanation = explanation;
  return nlohmann::json::parse(alert_json(e, false).dump());
}

CameraView camera(const std::string& name, const std::string& state) {
  CameraView c;
  c.name = name;
  c.source = "rtsp://192.168.1.20/" + name;
  c.state = state;
  c.fps = 12.5;
  c.frames = 1200;
  c.people = 1;
  c.last_frame_age_s = 0.1;
  return c;
}

// An OpsServer on a free port whose provider serves `cameras` (changeable under the lock).
class OpsLoopback : public ::testing::Test {
 protected:
  void SetUp() override {
    auto door = camera("door", "online");
    door.last_frame_jpeg = kJpeg;
    door.recent_events = {event_json("door", 2, "2026-12-25T09:12:05.000Z", "fell near the door"),
                          event_json("door", 1, "2026-12-25T09:10:00.000Z", "sat down")};
    auto yard = camera("front yard/2", "ended");
    yard.last_frame_jpeg = "yard-jpeg";
    yard.recent_events = {event_json("front yard/2", 7, "2026-12-25T09:11:00.000Z", "lay on the ground")};
    cameras = {door, yard};
    OpsProvider p;
    p.cameras = [this] {
      std::lock_guard<std::mutex> lk(mu);
      if (throw_now) throw std::runtime_error("camera table locked");
      return cameras;
    };
    p.metrics_text = [] { return std::string("# TYPE oad2d_frames_total counter\noad2d_frames_total 3\n"); };
    OpsServerOptions o;
    o.port = 0;
    server = std::make_unique<OpsServer>(o, p);
    ASSERT_GT(server->port(), 0);
    client = std::make_unique<httplib::Client>("127.0.0.1", server->port());
  }
  void set_state(std::size_t k, const std::string& state) {
    std::lock_guard<std::mutex> lk(mu);
    cameras.at(k).state = state;
  }

  std::mutex mu;
  std::vector<CameraView> cameras;
  bool throw_now = false;
  std::unique_ptr<OpsServer> server;
  std::unique_ptr<httplib::Client> client;
};

TEST_F(OpsLoopback, HealthIsOkOnlyWhileEveryCameraIsOnlineOrEnded) {
  auto res = client->Get("/health");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  auto j = nlohmann::json::parse(res->body);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["cameras"]["door"], "online");
  EXPECT_EQ(j["cameras"]["front yard/2"], "ended");
  set_state(0, "reconnecting");
  res = client->Get("/health");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 503);
  j = nlohmann::json::parse(res->body);
  EXPECT_EQ(j["status"], "degraded");
  EXPECT_EQ(j["cameras"]["door"], "reconnecting");
  int status = 0;
  EXPECT_EQ(health_json({camera("a", "starting")}, &status)["status"], "degraded");
  EXPECT_EQ(status, 503);
  EXPECT_EQ(health_json({}, &status)["status"], "ok");
  EXPECT_EQ(status, 200);
}

TEST_F(OpsLoopback, MetricsAreThePrometheusText) {
  const auto res = client->Get("/metrics");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "text/plain; version=0.0.4");
  EXPECT_EQ(res->body, "# TYPE oad2d_frames_total counter\noad2d_frames_total 3\n");
}

TEST_F(OpsLoopback, FrameBytesByUrlDecodedNameAnd404) {
  auto res = client->Get("/cameras/door/frame.jpg");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/jpeg");
  EXPECT_EQ(res->body, kJpeg);
  res = client->Get("/cameras/front%20yard%2F2/frame.jpg");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->body, "yard-jpeg");
  res = client->Get("/cameras/garage/frame.jpg");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  {
    std::lock_guard<std::mutex> lk(mu);
    cameras[0].last_frame_jpeg.clear();
  }
  res = client->Get("/cameras/door/frame.jpg");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);  // no frame yet
}

TEST_F(OpsLoopback, EventsAreEveryCamerasNewestFirst) {
  const auto res = client->Get("/events");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  const auto j = nlohmann::json::parse(res->body);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[0]["person"], 2);
  EXPECT_EQ(j[1]["camera"], "front yard/2");
  EXPECT_EQ(j[2]["explanation"], "sat down");
}

TEST_F(OpsLoopback, StatusPageEscapesEverythingAndSendsTheSecurityHeaders) {
  {
    std::lock_guard<std::mutex> lk(mu);
    cameras[0].name = kEvil;
    cameras[0].source = "\"><script>alert(3)</script>";
    cameras[0].last_error = "<iframe src=//evil>";
    cameras[0].recent_events[0]["explanation"] = "<img src=x onerror=alert(2)> & 'quoted'";
  }
  const auto res = client->Get("/");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(res->get_header_value("Content-Security-Policy"), "default-src 'none'; img-src 'self'; style-src 'unsafe-inline'");
  EXPECT_EQ(res->get_header_value("X-Content-Type-Options"), "nosniff");
  const std::string& page = res->body;
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_EQ(page.find("<iframe"), std::string::npos);
  EXPECT_EQ(page.find("<img src=x"), std::string::npos);
  EXPECT_NE(page.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(page.find("&lt;img src=x onerror=alert(2)&gt; &amp; &#39;quoted&#39;"), std::string::npos);
  EXPECT_NE(page.find("<meta http-equiv=\"refresh\" content=\"2\">"), std::string::npos);
  EXPECT_NE(page.find("src=\"/cameras/%3Cscript%3Ealert%281%29%3C%2Fscript%3E/frame.jpg\""), std::string::npos);
  EXPECT_NE(page.find("src=\"/cameras/front%20yard%2F2/frame.jpg\""), std::string::npos);
  EXPECT_NE(page.find("lay on the ground"), std::string::npos);
  EXPECT_NE(page.find("sat down"), std::string::npos);
  // The encoded evil name fetches its frame.
  const auto frame = client->Get("/cameras/%3Cscript%3Ealert%281%29%3C%2Fscript%3E/frame.jpg");
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->body, kJpeg);
}

TEST_F(OpsLoopback, UnknownPaths404OtherMethods405ProviderErrors500) {
  auto res = client->Get("/nothing");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  res = client->Post("/", "x", "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  EXPECT_EQ(res->get_header_value("Allow"), "GET, HEAD");
  res = client->Delete("/health");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  {
    std::lock_guard<std::mutex> lk(mu);
    throw_now = true;
  }
  res = client->Get("/health");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 500);
  EXPECT_NE(res->body.find("camera table locked"), std::string::npos);
}

TEST_F(OpsLoopback, ASecondServerOnTheSamePortIsAnInputError) {
  OpsServerOptions o;
  o.port = server->port();
  try {
    OpsServer second(o, OpsProvider{});
    FAIL() << "bound twice";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(server->port())), std::string::npos) << e.what();
  }
  server->stop();
  server->stop();  // idempotent
  // The port is free again once stopped.
  OpsServer again(o, OpsProvider{});
  EXPECT_EQ(again.port(), o.port);
  httplib::Client c("127.0.0.1", again.port());
  const auto res = c.Get("/health");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);  // no cameras: nothing unhealthy
}

TEST(OpsServerOptions, BadOptions) {
  OpsServerOptions o;
  o.port = 70000;
  EXPECT_THROW(OpsServer(o, OpsProvider{}), UsageError);
  o.port = 0;
  o.refresh_s = -1;
  EXPECT_THROW(OpsServer(o, OpsProvider{}), UsageError);
  o.refresh_s = 2;
  o.bind = "203.0.113.7";  // not an address of this machine
  EXPECT_THROW(OpsServer(o, OpsProvider{}), InputError);
}

TEST(OpsStatusPage, HtmlEscapeAndPureRendering) {
  EXPECT_EQ(html_escape("<a href=\"x\">'&'</a>"), "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(html_escape("plain text"), "plain text");
  const std::string none = render_status_page({}, 0);
  EXPECT_EQ(none.find("http-equiv=\"refresh\""), std::string::npos);
  EXPECT_NE(none.find("No cameras"), std::string::npos);
  auto c = camera("door", "offline");
  c.last_error = "connection lost";
  const std::string page = render_status_page({c}, 5);
  EXPECT_NE(page.find("content=\"5\""), std::string::npos);
  EXPECT_NE(page.find("no frame yet"), std::string::npos);  // no <img> without a frame
  EXPECT_EQ(page.find("<img"), std::string::npos);
  EXPECT_NE(page.find("connection lost"), std::string::npos);
  EXPECT_NE(page.find("state-offline"), std::string::npos);
  EXPECT_NE(page.find("No events yet"), std::string::npos);
  EXPECT_EQ(page.find("<script"), std::string::npos);
}

bool on_path(const std::string& program) {
  return test::run_command({"sh", "-c", "command -v " + program}).exit_code == 0;
}

// A frame for the page: a real JPEG from ffmpeg's test pattern when it is there.
std::string test_frame(const test::TempDir& tmp) {
  const std::string path = tmp.file("frame.jpg");
  if (on_path("ffmpeg") && test::run_command({"ffmpeg", "-v", "error", "-f", "lavfi", "-i", "testsrc=size=480x270:rate=1",
                                              "-frames:v", "1", "-y", path}).exit_code == 0)
    return test::read_text(path);
  return kJpeg;
}

TEST(OpsStatusPage, RendersInHeadlessChromium) {
  if (!on_path("chromium")) GTEST_SKIP() << "chromium not on PATH";
  test::TempDir tmp;
  auto door = camera("door", "online");
  door.last_frame_jpeg = test_frame(tmp);
  door.recent_events = {event_json("door", 2, "2026-12-25T09:12:05.000Z", "fell near the door and stayed down"),
                        event_json("door", 1, "2026-12-25T09:10:00.000Z", "sat down suddenly")};
  door.recent_events[1]["type"] = "closed";
  door.recent_events[1]["close_reason"] = "normal again";
  door.recent_events[1]["confidence"] = nullptr;
  auto evil = camera(kEvil, "reconnecting");
  evil.fps = 0;
  evil.last_error = "rtsp: connection timed out <b>bold?</b>";
  evil.recent_events = {event_json(kEvil, 4, "2026-12-25T09:11:00.000Z", "<script>alert(2)</script> lay on the ground")};
  OpsProvider p;
  p.cameras = [&] { return std::vector<CameraView>{door, evil}; };
  OpsServerOptions o;
  o.port = 0;
  o.refresh_s = 60;  // no reload while Chromium renders
  OpsServer server(o, p);
  const std::string url = "http://127.0.0.1:" + std::to_string(server.port()) + "/";
  const std::vector<std::string> base = {"timeout", "60", "chromium", "--headless", "--no-sandbox", "--disable-gpu",
                                         "--user-data-dir=" + tmp.file("profile")};
  auto dump_args = base;
  dump_args.insert(dump_args.end(), {"--dump-dom", url});
  const auto dom = test::run_command(dump_args);
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  EXPECT_NE(dom.out.find(">door "), std::string::npos) << dom.out.substr(0, 2000);
  EXPECT_NE(dom.out.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(dom.out.find("fell near the door and stayed down"), std::string::npos);
  EXPECT_NE(dom.out.find("lay on the ground"), std::string::npos);
  EXPECT_NE(dom.out.find("normal again"), std::string::npos);
  EXPECT_EQ(dom.out.find("<script"), std::string::npos);  // no script element, the evil text stayed text
  EXPECT_EQ(dom.out.find("<b>"), std::string::npos);
  const std::string png = tmp.file("status.png");
  auto shot_args = base;
  shot_args.insert(shot_args.end(), {"--screenshot=" + png, "--window-size=1200,900", url});
  const auto shot = test::run_command(shot_args);
  ASSERT_EQ(shot.exit_code, 0) << shot.err;
  ASSERT_TRUE(std::filesystem::exists(png)) << shot.err;
  const std::string bytes = test::read_text(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  if (const char* keep = std::getenv("OAD2D_OPS_SCREENSHOT")) std::filesystem::copy_file(png, keep, std::filesystem::copy_options::overwrite_existing);
}

}  // namespace
}  // namespace oad2d::alerts
