// The webhook sink against real loopback receivers (src/alerts/webhook_sink.hpp): delivery,
// retries, timeouts and the bounded queue, refused connections, HTTPS certificate checks.
#include <httplib.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "oad2d/alerts/webhook_sink.hpp"
#include "oad2d/core/error.hpp"
#include "support/test_support.hpp"

namespace oad2d::alerts {
namespace {

using Clock = std::chrono::steady_clock;

// Polls until f() holds or max_s passes (a bound against hangs, not a timing assertion).
template <class F>
bool eventually(F f, double max_s = 30) {
  const auto t0 = Clock::now();
  while (!f()) {
    if (std::chrono::duration<double>(Clock::now() - t0).count() > max_s) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

AlertEvent make_event(int n, const std::string& snapshot = "") {
  AlertEvent e;
  e.kind = "alert";
  e.event_id = "door-20261225T091203Z-" + std::to_string(n);
  e.camera = "door";
  e.person_id = n;
  e.condition = "falling_down";
  e.confidence = 0.9;
  e.explanation = "the person fell";
  e.snapshot_jpeg = snapshot;
  return e;
}

// Serves srv on 127.0.0.1 (any free port) on a thread for the object's lifetime.
class Serving {
 public:
  explicit Serving(httplib::Server& srv) : srv_(srv) {
    port_ = srv_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { srv_.listen_after_bind(); });
    while (port_ > 0 && !srv_.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~Serving() {
    srv_.stop();
    thread_.join();
  }
  int port() const { return port_; }

 private:
  httplib::Server& srv_;
  std::thread thread_;
  int port_ = 0;
};

// One receiver with a path per behaviour.
class WebhookReceiver : public ::testing::Test {
 protected:
  void SetUp() override {
    srv.Post("/ok", [this](const httplib::Request& req, httplib::Response& res) {
      std::lock_guard<std::mutex> lk(mu);
      bodies.push_back(req.body);
      content_type = req.get_header_value("Content-Type");
      authorization = req.get_header_value("Authorization");
      res.set_content("thanks", "text/plain");
    });
    srv.Post("/flaky", [this](const httplib::Request& req, httplib::Response& res) {
      if (++hits_flaky <= 2) {
        res.status = 500;
        return;
      }
      std::lock_guard<std::mutex> lk(mu);
      bodies.push_back(req.body);
    });
    srv.Post("/down", [this](const httplib::Request&, httplib::Response& res) {
      ++hits_down;
      res.status = 500;
      res.set_content("overloaded", "text/plain");
    });
    srv.Post("/missing", [this](const httplib::Request&, httplib::Response& res) {
      ++hits_missing;
      res.status = 404;
    });
    srv.Post("/hang", [this](const httplib::Request&, httplib::Response& res) {
      ++hits_hang;
      std::unique_lock<std::mutex> lk(mu);
      release_cv.wait_for(lk, std::chrono::seconds(5), [this] { return released; });
      res.set_content("late", "text/plain");
    });
    serving = std::make_unique<Serving>(srv);
    ASSERT_GT(serving->port(), 0);
  }
  void TearDown() override {
    {
      std::lock_guard<std::mutex> lk(mu);
      released = true;
    }
    release_cv.notify_all();
    serving.reset();
  }
  WebhookOptions opts(const std::string& path) const {
    WebhookOptions o;
    o.url = "http://127.0.0.1:" + std::to_string(serving->port()) + path;
    o.backoff_initial_s = 0.01;
    o.backoff_max_s = 0.05;
    o.read_timeout_s = 5;
    return o;
  }
  std::vector<std::string> received() {
    std::lock_guard<std::mutex> lk(mu);
    return bodies;
  }

  httplib::Server srv;
  std::unique_ptr<Serving> serving;
  std::mutex mu;
  std::condition_variable release_cv;
  bool released = false;
  std::vector<std::string> bodies;
  std::string content_type, authorization;
  std::atomic<int> hits_flaky{0}, hits_down{0}, hits_missing{0}, hits_hang{0};
};

TEST_F(WebhookReceiver, DeliversJsonWithSnapshotAndHeadersInOrder) {
  auto o = opts("/ok");
  o.headers = {{"Authorization", "Bearer s3cret"}};
  WebhookSink sink(o);
  EXPECT_EQ(sink.name(), "webhook");
  const std::string jpeg("\xff\xd8\xff\xe0\0\x10JFIF\xff\xd9", 12);
  sink.publish(make_event(0, jpeg));
  ASSERT_TRUE(eventually([&] { return sink.stats().sent == 1; })) << sink.stats().last_error;
  const auto first = nlohmann::json::parse(received().at(0));
  EXPECT_EQ(first["type"], "alert");
  EXPECT_EQ(first["event_id"], "door-20261225T091203Z-0");
  EXPECT_EQ(first["snapshot_jpeg_base64"], base64_encode(jpeg));
  EXPECT_EQ(content_type, "application/json");
  EXPECT_EQ(authorization, "Bearer s3cret");
  for (int k = 1; k <= 5; ++k) sink.publish(make_event(k));
  sink.flush(30);
  const auto s = sink.stats();
  EXPECT_EQ(s.sent, 6);
  EXPECT_EQ(s.failed + s.dropped + s.queued, 0);
  EXPECT_EQ(s.last_error, "");
  const auto all = received();
  ASSERT_EQ(all.size(), 6u);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(nlohmann::json::parse(all[k])["person"], k);  // publish order
  sink.publish(make_event(7));  // after flush: counted, not sent
  EXPECT_EQ(sink.stats().dropped, 1);
}

TEST_F(WebhookReceiver, SnapshotIsLeftOutWhenNotEmbedded) {
  auto o = opts("/ok");
  o.embed_snapshot = false;
  WebhookSink sink(o);
  sink.publish(make_event(0, "jpeg"));
  sink.flush(30);
  ASSERT_EQ(sink.stats().sent, 1);
  EXPECT_FALSE(nlohmann::json::parse(received().at(0)).contains("snapshot_jpeg_base64"));
}

TEST_F(WebhookReceiver, ServerErrorsAreRetriedThenDeliveredOnce) {
  WebhookSink sink(opts("/flaky"));
  sink.publish(make_event(0));
  ASSERT_TRUE(eventually([&] { return sink.stats().sent == 1; })) << sink.stats().last_error;
  EXPECT_EQ(hits_flaky.load(), 3);  // two 500s, then 200
  EXPECT_EQ(received().size(), 1u);
  EXPECT_EQ(sink.stats().failed, 0);
}

TEST_F(WebhookReceiver, PersistentServerErrorFailsAfterMaxRetries) {
  auto o = opts("/down");
  o.max_retries = 2;
  WebhookSink sink(o);
  sink.publish(make_event(0));
  ASSERT_TRUE(eventually([&] { return sink.stats().failed == 1; }));
  EXPECT_EQ(hits_down.load(), 3);
  const auto s = sink.stats();
  EXPECT_EQ(s.sent, 0);
  EXPECT_NE(s.last_error.find("HTTP 500"), std::string::npos) << s.last_error;
  EXPECT_NE(s.last_error.find("/down"), std::string::npos) << s.last_error;
  EXPECT_NE(s.last_error.find("3 attempt"), std::string::npos) << s.last_error;
}

TEST_F(WebhookReceiver, ClientErrorFailsWithoutRetries) {
  WebhookSink sink(opts("/missing"));
  sink.publish(make_event(0));
  ASSERT_TRUE(eventually([&] { return sink.stats().failed == 1; }));
  sink.flush(30);
  EXPECT_EQ(hits_missing.load(), 1);
  EXPECT_NE(sink.stats().last_error.find("HTTP 404"), std::string::npos) << sink.stats().last_error;
}

TEST_F(WebhookReceiver, HangingReceiverNeverBlocksPublishAndTheQueueIsBounded) {
  auto o = opts("/hang");
  o.connect_timeout_s = o.read_timeout_s = o.write_timeout_s = 0.2;
  o.max_retries = 1;
  o.max_queue = 2;
  WebhookSink sink(o);
  sink.publish(make_event(0));
  ASSERT_TRUE(eventually([&] { return hits_hang.load() >= 1; }));  // the worker waits on the receiver
  for (int k = 1; k <= 20; ++k) sink.publish(make_event(k));       // ... and publish does not
  auto s = sink.stats();
  EXPECT_GT(s.dropped, 0);
  EXPECT_LE(s.queued, 3);  // max_queue waiting + the one under way
  ASSERT_TRUE(eventually([&] { return sink.stats().failed >= 1; }));
  EXPECT_NE(sink.stats().last_error.find("timed out"), std::string::npos) << sink.stats().last_error;
  const auto t0 = Clock::now();
  sink.flush(0.3);
  EXPECT_LT(seconds_since(t0), 15.0);  // a hang guard: 0.3 s + one 0.2 s attempt is the expectation
  s = sink.stats();
  EXPECT_EQ(s.queued, 0);
  EXPECT_EQ(s.sent + s.failed + s.dropped, 21);
}

TEST_F(WebhookReceiver, FlushCutsALongBackOffShort) {
  auto o = opts("/down");
  o.max_retries = 3;
  o.backoff_initial_s = o.backoff_max_s = 600;
  WebhookSink sink(o);
  sink.publish(make_event(0));
  ASSERT_TRUE(eventually([&] { return hits_down.load() >= 1; }));
  const auto t0 = Clock::now();
  sink.flush(0);
  EXPECT_LT(seconds_since(t0), 60.0);  // far below the 600 s back-off
  EXPECT_EQ(sink.stats().failed, 1);
  EXPECT_EQ(hits_down.load(), 1);
}

int unused_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

TEST(WebhookSinkNoServer, RefusedConnectionIsFailedAndNamed) {
  const int port = unused_loopback_port();
  ASSERT_GT(port, 0);
  WebhookOptions o;
  o.url = "http://127.0.0.1:" + std::to_string(port) + "/hook";
  o.max_retries = 1;
  o.backoff_initial_s = o.backoff_max_s = 0.01;
  WebhookSink sink(o);
  sink.publish(make_event(0));
  ASSERT_TRUE(eventually([&] { return sink.stats().failed == 1; }));
  const std::string e = sink.stats().last_error;
  EXPECT_NE(e.find("connection refused"), std::string::npos) << e;
  EXPECT_NE(e.find("127.0.0.1:" + std::to_string(port) + "/hook"), std::string::npos) << e;
  EXPECT_NE(e.find("2 attempt"), std::string::npos) << e;
}

TEST(WebhookSinkNoServer, HttpsVerifiesTheServerCertificate) {
  test::TempDir tmp;
  const std::string key = tmp.file("k.pem"), cert = tmp.file("c.pem");
  const auto gen = test::run_command({"openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", key, "-out",
                                      cert, "-days", "1", "-subj", "/CN=127.0.0.1", "-addext", "subjectAltName=IP:127.0.0.1"});
  if (gen.exit_code == 127) GTEST_SKIP() << "openssl CLI not available";
  ASSERT_EQ(gen.exit_code, 0) << gen.err;
  httplib::SSLServer srv(cert.c_str(), key.c_str());
  ASSERT_TRUE(srv.is_valid());
  std::atomic<int> hits{0};
  srv.Post("/hook", [&](const httplib::Request&, httplib::Response& res) {
    ++hits;
    res.set_content("ok", "text/plain");
  });
  Serving serving(srv);
  WebhookOptions o;
  o.url = "https://127.0.0.1:" + std::to_string(serving.port()) + "/hook";
  o.max_retries = 2;
  o.backoff_initial_s = o.backoff_max_s = 0.01;
  {
    WebhookSink sink(o);  // the system CA bundle does not know the self-signed certificate
    sink.publish(make_event(0));
    ASSERT_TRUE(eventually([&] { return sink.stats().failed == 1; }));
    EXPECT_NE(sink.stats().last_error.find("certificate"), std::string::npos) << sink.stats().last_error;
    EXPECT_NE(sink.stats().last_error.find("1 attempt"), std::string::npos) << sink.stats().last_error;
  }
  EXPECT_EQ(hits.load(), 0);
  o.ca_file = cert;
  {
    WebhookSink sink(o);
    sink.publish(make_event(1));
    ASSERT_TRUE(eventually([&] { return sink.stats().sent == 1; })) << sink.stats().last_error;
  }
  EXPECT_EQ(hits.load(), 1);
  o.url = "https://localhost:" + std::to_string(serving.port()) + "/hook";  // trusted, but another name
  {
    WebhookSink sink(o);
    sink.publish(make_event(2));
    ASSERT_TRUE(eventually([&] { return sink.stats().failed == 1; }));
    EXPECT_NE(sink.stats().last_error.find("certificate"), std::string::npos) << sink.stats().last_error;
  }
  EXPECT_EQ(hits.load(), 1);
}

TEST(WebhookSinkOptions, BadUrlsAndNumbersAreUsageErrors) {
  auto make = [](const std::string& url) {
    WebhookOptions o;
    o.url = url;
    return o;
  };
  for (const std::string url : {"", "ftp://host/x", "localhost:8080/x", "http://", "http:///path", "http://host:/x",
                                "http://host:99999/x", "http://host:0/x", "http://host:8o/x", "http://user:pw@host/x",
                                "http://ho st/x", "http://[::1/x", "https://host\n/x"})
    EXPECT_THROW(WebhookSink{make(url)}, UsageError) << url;
  std::vector<WebhookOptions> bad(8, make("http://127.0.0.1:9/x"));
  bad[0].connect_timeout_s = 0;
  bad[1].read_timeout_s = -1;
  bad[2].write_timeout_s = std::nan("");
  bad[3].max_retries = -1;
  bad[4].backoff_initial_s = -0.5;
  bad[5].backoff_max_s = 0.1;  // below the initial 0.5
  bad[6].max_queue = 0;
  bad[7].headers = {{"X-Evil", "a\r\nInjected: yes"}};
  for (std::size_t k = 0; k < bad.size(); ++k) EXPECT_THROW(WebhookSink{bad[k]}, UsageError) << k;
  auto missing_ca = make("https://127.0.0.1:9/x");
  missing_ca.ca_file = "/nonexistent/ca.pem";
  EXPECT_THROW(WebhookSink{missing_ca}, UsageError);
  EXPECT_NO_THROW(WebhookSink{make("HTTPS://example.invalid")});  // no network in the constructor
}

TEST(WebhookSinkOptions, UrlPartsBackOffAndRetryableStatuses) {
  const auto u = parse_webhook_url("HTTPS://Example.org/hook/a?token=abc#frag");
  EXPECT_EQ(u.scheme, "https");
  EXPECT_EQ(u.host, "Example.org");
  EXPECT_EQ(u.port, 443);
  EXPECT_EQ(u.target, "/hook/a?token=abc");
  EXPECT_EQ(u.shown(), "https://Example.org/hook/a?...");  // a secret in the query stays out of logs
  const auto v6 = parse_webhook_url("http://[::1]:8080");
  EXPECT_EQ(v6.host, "[::1]");
  EXPECT_EQ(v6.port, 8080);
  EXPECT_EQ(v6.target, "/");
  EXPECT_EQ(v6.origin(), "http://[::1]:8080");
  EXPECT_EQ(v6.shown(), "http://[::1]:8080/");
  EXPECT_EQ(parse_webhook_url("http://h?x=1").target, "/?x=1");
  EXPECT_EQ(parse_webhook_url("http://h").port, 80);
  WebhookOptions o;  // 0.5 s doubling, at most 30 s
  EXPECT_DOUBLE_EQ(webhook_backoff_s(o, 1), 0.5);
  EXPECT_DOUBLE_EQ(webhook_backoff_s(o, 2), 1.0);
  EXPECT_DOUBLE_EQ(webhook_backoff_s(o, 3), 2.0);
  EXPECT_DOUBLE_EQ(webhook_backoff_s(o, 10), 30.0);
  EXPECT_DOUBLE_EQ(webhook_backoff_s(o, 1000), 30.0);
  for (int s : {500, 502, 503, 504, 408, 429}) EXPECT_TRUE(webhook_status_retryable(s)) << s;
  for (int s : {400, 401, 403, 404, 410, 413, 302}) EXPECT_FALSE(webhook_status_retryable(s)) << s;
}

}  // namespace
}  // namespace oad2d::alerts
