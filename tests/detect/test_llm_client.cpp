// The OpenAI-compatible client against a real loopback HTTP server (src/detect/llm_client.hpp).
#include <httplib.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "oad2d/detect/llm_client.hpp"
#include "support/test_support.hpp"

namespace d = oad2d::detect;
namespace fs = std::filesystem;

namespace {

std::string completion(const std::string& content) {
  return nlohmann::json{{"id", "x"}, {"object", "chat.completion"},
                        {"choices", {{{"index", 0}, {"message", {{"role", "assistant"}, {"content", content}}}}}}}
      .dump();
}

// A loopback server speaking /v1/chat/completions under several prefixes with different
// behaviours; it runs on its own thread for the lifetime of the fixture.
class LoopbackLlm : public ::testing::Test {
 protected:
  void SetUp() override {
    srv.Post("/ok/v1/chat/completions", [this](const httplib::Request& req, httplib::Response& res) {
      ++hits_ok;
      last_auth = req.get_header_value("Authorization");
      const auto j = nlohmann::json::parse(req.body);
      last_model = j.value("model", "");
      const std::string user = j["messages"].back()["content"];
      res.set_content(completion("echo: " + user), "application/json");
    });
    srv.Post("/flaky/v1/chat/completions", [this](const httplib::Request&, httplib::Response& res) {
      // Two 500s, then an answer.
      if (++hits_flaky <= 2) {
        res.status = 500;
        res.set_content("overloaded", "text/plain");
        return;
      }
      res.set_content(completion("finally"), "application/json");
    });
    srv.Post("/down/v1/chat/completions", [this](const httplib::Request&, httplib::Response& res) {
      ++hits_down;
      res.status = 503;
      res.set_content("down", "text/plain");
    });
    srv.Post("/bad/v1/chat/completions", [this](const httplib::Request&, httplib::Response& res) {
      ++hits_bad;
      res.status = 400;
      res.set_content("{\"error\": \"bad request\"}", "application/json");
    });
    srv.Post("/garbage/v1/chat/completions", [this](const httplib::Request&, httplib::Response& res) {
      ++hits_garbage;
      res.set_content("<html>not json</html>", "text/html");
    });
    srv.Post("/nochoice/v1/chat/completions", [](const httplib::Request&, httplib::Response& res) {
      res.set_content("{\"choices\": []}", "application/json");
    });
    srv.Post("/slow/v1/chat/completions", [this](const httplib::Request&, httplib::Response& res) {
      ++hits_slow;
      std::this_thread::sleep_for(std::chrono::milliseconds(slow_ms));
      res.set_content(completion("late"), "application/json");
    });
    srv.Post("/count/v1/chat/completions", [this](const httplib::Request&, httplib::Response& res) {
      const int now = ++in_flight;
      int prev = max_in_flight.load();
      while (now > prev && !max_in_flight.compare_exchange_weak(prev, now)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      --in_flight;
      res.set_content(completion("counted"), "application/json");
    });
    port = srv.bind_to_any_port("127.0.0.1");
    ASSERT_GT(port, 0);
    thread = std::thread([this] { srv.listen_after_bind(); });
    while (!srv.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  void TearDown() override {
    srv.stop();
    if (thread.joinable()) thread.join();
  }
  d::LlmOptions opts(const std::string& prefix) const {
    d::LlmOptions o;
    o.url = "http://127.0.0.1:" + std::to_string(port) + prefix;
    o.model = "test-model";
    o.backoff_s = 0.01;
    o.read_timeout_s = 2;
    return o;
  }

  httplib::Server srv;
  std::thread thread;
  int port = 0;
  std::atomic<int> hits_ok{0}, hits_flaky{0}, hits_down{0}, hits_bad{0}, hits_garbage{0}, hits_slow{0};
  std::atomic<int> in_flight{0}, max_in_flight{0};
  int slow_ms = 1500;
  std::string last_auth, last_model;
};

const std::vector<d::ChatMessage> kMsgs = {{"system", "judge"}, {"user", "a person walks"}};

}  // namespace

TEST_F(LoopbackLlm, Success) {
  auto o = opts("/ok");
  o.api_key = "sk-test";
  d::LlmClient c(o);
  const auto r = c.chat(kMsgs);
  EXPECT_EQ(r.content, "echo: a person walks");
  EXPECT_FALSE(r.cached);
  EXPECT_EQ(r.attempts, 1);
  EXPECT_EQ(last_auth, "Bearer sk-test");
  EXPECT_EQ(last_model, "test-model");
  // A base URL ending in /v1 or the full endpoint is not doubled.
  for (const std::string tail : {"/ok/v1", "/ok/v1/", "/ok/v1/chat/completions"}) {
    auto o2 = opts(tail);
    EXPECT_EQ(d::LlmClient(o2).chat(kMsgs).content, "echo: a person walks") << tail;
  }
}

TEST_F(LoopbackLlm, RetriesServerErrorsThenSucceeds) {
  d::LlmClient c(opts("/flaky"));
  const auto r = c.chat(kMsgs);
  EXPECT_EQ(r.content, "finally");
  EXPECT_EQ(r.attempts, 3);
  EXPECT_EQ(hits_flaky.load(), 3);
}

TEST_F(LoopbackLlm, PersistentServerErrorIsBoundedAndReported) {
  auto o = opts("/down");
  o.max_retries = 3;
  d::LlmClient c(o);
  try {
    c.chat(kMsgs);
    FAIL() << "no error";
  } catch (const d::LlmError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("HTTP 503"), std::string::npos) << m;
    EXPECT_NE(m.find("4 attempt"), std::string::npos) << m;
    EXPECT_NE(m.find("/down/v1/chat/completions"), std::string::npos) << m;
  }
  EXPECT_EQ(hits_down.load(), 4);
}

TEST_F(LoopbackLlm, ClientErrorsAndGarbageAreNotRetried) {
  d::LlmClient bad(opts("/bad"));
  EXPECT_THROW(bad.chat(kMsgs), d::LlmError);
  EXPECT_EQ(hits_bad.load(), 1);
  d::LlmClient garbage(opts("/garbage"));
  try {
    garbage.chat(kMsgs);
    FAIL();
  } catch (const d::LlmError& e) {
    EXPECT_NE(std::string(e.what()).find("not JSON"), std::string::npos) << e.what();
  }
  EXPECT_EQ(hits_garbage.load(), 1);
  d::LlmClient nochoice(opts("/nochoice"));
  try {
    nochoice.chat(kMsgs);
    FAIL();
  } catch (const d::LlmError& e) {
    EXPECT_NE(std::string(e.what()).find("choices[0].message.content"), std::string::npos) << e.what();
  }
}

TEST_F(LoopbackLlm, TimeoutOnSlowServerThenPatientClientSucceeds) {
  auto o = opts("/slow");
  o.read_timeout_s = 0.3;
  o.max_retries = 1;
  slow_ms = 1200;
  d::LlmClient impatient(o);
  try {
    impatient.chat(kMsgs);
    FAIL();
  } catch (const d::LlmError& e) {
    EXPECT_NE(std::string(e.what()).find("2 attempt"), std::string::npos) << e.what();
  }
  EXPECT_EQ(hits_slow.load(), 2);
  slow_ms = 200;
  o.read_timeout_s = 10;
  EXPECT_EQ(d::LlmClient(o).chat(kMsgs).content, "late");
}

TEST(LlmClientNoServer, RefusedConnectionIsReported) {
  // A loopback port nobody listens on: bound (not listening) to learn a free number, closed.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  const int port = ntohs(a.sin_port);
  d::LlmOptions o;
  o.url = "http://127.0.0.1:" + std::to_string(port);
  o.max_retries = 1;
  o.backoff_s = 0.01;
  o.read_timeout_s = 5;
  d::LlmClient c(o);
  try {
    c.chat(kMsgs);
    FAIL();
  } catch (const d::LlmError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("request failed"), std::string::npos) << m;
    EXPECT_NE(m.find("2 attempt"), std::string::npos) << m;
  }
}

TEST(LlmClientNoServer, BadConfiguration) {
  d::LlmOptions o;
  EXPECT_THROW(d::LlmClient{o}, oad2d::UsageError);  // no URL
  o.url = "ftp://host";
  EXPECT_THROW(d::LlmClient{o}, oad2d::UsageError);
  o.url = "localhost:8080";
  EXPECT_THROW(d::LlmClient{o}, oad2d::UsageError);
  o.url = "https://example.invalid";  // HTTPS is accepted (built with OpenSSL)
  EXPECT_NO_THROW(d::LlmClient{o});
}

TEST(LlmClientNoServer, EnvironmentFillsEmptyFields) {
  setenv("OAD2D_LLM_URL", "http://127.0.0.1:1", 1);
  setenv("OAD2D_LLM_MODEL", "env-model", 1);
  setenv("OAD2D_LLM_API_KEY", "env-key", 1);
  d::LlmOptions o;
  o.model = "flag-model";
  d::apply_llm_environment(o);
  EXPECT_EQ(o.url, "http://127.0.0.1:1");
  EXPECT_EQ(o.model, "flag-model");
  EXPECT_EQ(o.api_key, "env-key");
  unsetenv("OAD2D_LLM_URL");
  unsetenv("OAD2D_LLM_MODEL");
  unsetenv("OAD2D_LLM_API_KEY");
  d::LlmOptions e;
  d::apply_llm_environment(e);
  EXPECT_EQ(e.url, "");
  EXPECT_EQ(e.model, "default");
}

TEST_F(LoopbackLlm, CacheMakesRerunsFreeAndIsKeyedByTheRequest) {
  oad2d::test::TempDir tmp;
  auto o = opts("/ok");
  o.cache_dir = tmp.file("cache");
  d::LlmClient c(o);
  const auto a = c.chat(kMsgs);
  EXPECT_FALSE(a.cached);
  EXPECT_EQ(hits_ok.load(), 1);
  const auto b = c.chat(kMsgs);
  EXPECT_TRUE(b.cached);
  EXPECT_EQ(b.content, a.content);
  EXPECT_EQ(b.attempts, 0);
  EXPECT_EQ(hits_ok.load(), 1);
  // A new client over the same folder (a re-run) still hits the cache.
  EXPECT_TRUE(d::LlmClient(o).chat(kMsgs).cached);
  EXPECT_EQ(hits_ok.load(), 1);
  const std::string file = tmp.file("cache") + "/" + d::llm_request_hash(o, kMsgs) + ".json";
  ASSERT_TRUE(fs::exists(file));
  // Different messages or a different model are different keys.
  auto other = kMsgs;
  other[1].content = "a person falls";
  EXPECT_NE(d::llm_request_hash(o, other), d::llm_request_hash(o, kMsgs));
  EXPECT_FALSE(c.chat(other).cached);
  EXPECT_EQ(hits_ok.load(), 2);
  auto o2 = o;
  o2.model = "another";
  EXPECT_NE(d::llm_request_hash(o2, kMsgs), d::llm_request_hash(o, kMsgs));
  // The URL and key are not part of the key (the same request to a mirror is the same answer).
  auto o3 = o;
  o3.api_key = "k";
  o3.url = "http://elsewhere:1";
  EXPECT_EQ(d::llm_request_hash(o3, kMsgs), d::llm_request_hash(o, kMsgs));
  // A damaged entry is ignored and rewritten.
  oad2d::test::write_text(file, "{ broken");
  EXPECT_FALSE(c.chat(kMsgs).cached);
  EXPECT_EQ(hits_ok.load(), 3);
  EXPECT_TRUE(c.chat(kMsgs).cached);
  // No temporary files left behind (atomic writes).
  for (const auto& e : fs::directory_iterator(tmp.file("cache")))
    EXPECT_EQ(e.path().extension(), ".json") << e.path();
}

TEST_F(LoopbackLlm, ConcurrencyLimitAndBatchOrder) {
  auto o = opts("/count");
  o.max_concurrency = 2;
  d::LlmClient c(o);
  std::vector<std::vector<d::ChatMessage>> reqs(6, kMsgs);
  const auto r = c.chat_batch(reqs);
  ASSERT_EQ(r.size(), 6u);
  for (const auto& x : r) {
    EXPECT_EQ(x.error, "");
    EXPECT_EQ(x.reply.content, "counted");
  }
  EXPECT_LE(max_in_flight.load(), 2);
  EXPECT_GE(max_in_flight.load(), 1);
  // Failures in a batch are per request.
  d::LlmClient bad(opts("/bad"));
  const auto rb = bad.chat_batch({kMsgs, kMsgs});
  for (const auto& x : rb) EXPECT_NE(x.error.find("HTTP 400"), std::string::npos);
}
