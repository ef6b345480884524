// OpenAI-compatible chat client over cpp-httplib (contract in llm_client.hpp).
#include "oad2d/detect/llm_client.hpp"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "oad2d/core/atomic_file.hpp"

namespace fs = std::filesystem;

namespace oad2d::detect {

namespace {

std::string env_or(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

struct ParsedUrl {
  std::string origin;  // scheme://host[:port]
  std::string path;    // .../v1/chat/completions
};

ParsedUrl parse_url(const std::string& url) {
  const auto sep = url.find("://");
  if (sep == std::string::npos) throw UsageError("LLM URL '" + url + "' has no scheme (http:// or https://)");
  const std::string scheme = url.substr(0, sep);
  if (scheme != "http" && scheme != "https") throw UsageError("LLM URL '" + url + "': scheme must be http or https");
  const auto slash = url.find('/', sep + 3);
  ParsedUrl p;
  p.origin = url.substr(0, slash);
  if (p.origin.size() <= sep + 3) throw UsageError("LLM URL '" + url + "' has no host");
  std::string prefix = slash == std::string::npos ? "" : url.substr(slash);
  while (!prefix.empty() && prefix.back() == '/') prefix.pop_back();
  for (const std::string tail : {"/chat/completions", "/v1"}) {
    if (prefix.size() >= tail.size() && prefix.compare(prefix.size() - tail.size(), tail.size(), tail) == 0)
      prefix.erase(prefix.size() - tail.size());
  }
  p.path = prefix + "/v1/chat/completions";
  return p;
}

nlohmann::ordered_json request_json(const LlmOptions& o, const std::vector<ChatMessage>& messages) {
  nlohmann::ordered_json j;
  j["model"] = o.model;
  j["messages"] = nlohmann::ordered_json::array();
  for (const auto& m : messages) j["messages"].push_back({{"role", m.role}, {"content", m.content}});
  j["temperature"] = o.temperature;
  j["max_tokens"] = o.max_tokens;
  j["seed"] = o.seed;
  return j;
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// Outcome of one HTTP attempt.
struct Attempt {
  bool ok = false;
  bool retryable = false;
  std::string content, error;
};

}  // namespace

void apply_llm_environment(LlmOptions& o) {
  if (o.url.empty()) o.url = env_or("OAD2D_LLM_URL");
  if (o.model.empty()) o.model = env_or("OAD2D_LLM_MODEL");
  if (o.model.empty()) o.model = "default";
  if (o.api_key.empty()) o.api_key = env_or("OAD2D_LLM_API_KEY");
}

std::string llm_request_hash(const LlmOptions& o, const std::vector<ChatMessage>& messages) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(request_json(o, messages).dump())));
  return buf;
}

struct LlmClient::Impl {
  LlmOptions o;
  ParsedUrl url;
  mutable std::mutex mu;
  mutable std::condition_variable cv;
  mutable int in_flight = 0;

  Attempt attempt(const std::string& body) const {
    Attempt a;
    httplib::Client cli(url.origin);
    auto secs = [](double s, time_t& sec, time_t& usec) {
      sec = static_cast<time_t>(s);
      usec = static_cast<time_t>((s - static_cast<double>(sec)) * 1e6);
    };
    time_t s = 0, us = 0;
    secs(o.connect_timeout_s, s, us);
    cli.set_connection_timeout(s, us);
    secs(o.read_timeout_s, s, us);
    cli.set_read_timeout(s, us);
    cli.set_write_timeout(s, us);
    httplib::Headers headers;
    if (!o.api_key.empty()) headers.emplace("Authorization", "Bearer " + o.api_key);
    auto res = cli.Post(url.path.c_str(), headers, body, "application/json");
    if (!res) {
      a.retryable = true;
      a.error = "request failed: " + httplib::to_string(res.error());
      return a;
    }
    if (res->status == 429 || res->status >= 500) {
      a.retryable = true;
      a.error = "HTTP " + std::to_string(res->status) + ": " + res->body.substr(0, 200);
      return a;
    }
    if (res->status < 200 || res->status >= 300) {
      a.error = "HTTP " + std::to_string(res->status) + ": " + res->body.substr(0, 200);
      return a;
    }
    const auto j = nlohmann::json::parse(res->body, nullptr, false);
    if (j.is_discarded()) {
      a.error = "the reply is not JSON: " + res->body.substr(0, 200);
      return a;
    }
    try {
      const auto& c = j.at("choices").at(0).at("message").at("content");
      if (!c.is_string()) throw std::runtime_error("content is not a string");
      a.content = c.get<std::string>();
      a.ok = true;
    } catch (const std::exception&) {
      a.error = "the reply has no choices[0].message.content: " + res->body.substr(0, 200);
    }
    return a;
  }
};

LlmClient::LlmClient(LlmOptions options) : impl_(std::make_unique<Impl>()) {
  if (options.url.empty())
    throw UsageError("no LLM server configured (--llm-url or OAD2D_LLM_URL, e.g. http://127.0.0.1:8080)");
  if (options.model.empty()) options.model = "default";
  if (options.max_retries < 0 || options.max_concurrency < 1 || !(options.read_timeout_s > 0) ||
      !(options.connect_timeout_s > 0) || options.backoff_s < 0)
    throw UsageError("LLM client: bad retry / timeout / concurrency settings");
  impl_->url = parse_url(options.url);
  impl_->o = std::move(options);
}
LlmClient::~LlmClient() = default;
LlmClient::LlmClient(LlmClient&&) noexcept = default;
LlmClient& LlmClient::operator=(LlmClient&&) noexcept = default;

const LlmOptions& LlmClient::options() const { return impl_->o; }

LlmReply LlmClient::chat(const std::vector<ChatMessage>& messages) const {
  const auto& o = impl_->o;
  const auto req = request_json(o, messages);
  const std::string body = req.dump();
  std::string cache_file;
  if (!o.cache_dir.empty()) {
    cache_file = (fs::path(o.cache_dir) / (llm_request_hash(o, messages) + ".json")).string();
    std::error_code ec;
    if (fs::exists(cache_file, ec)) {
      try {
        const auto j = nlohmann::ordered_json::parse(read_file(cache_file));
        if (j.at("request") == req) return {j.at("content").get<std::string>(), true, 0};
      } catch (const std::exception&) {
        // A damaged or colliding entry is ignored and rewritten below.
      }
    }
  }
  {
    std::unique_lock<std::mutex> lk(impl_->mu);
    impl_->cv.wait(lk, [&] { return impl_->in_flight < o.max_concurrency; });
    ++impl_->in_flight;
  }
  struct Release {
    const Impl* i;
    ~Release() {
      {
        std::lock_guard<std::mutex> lk(i->mu);
        --i->in_flight;
      }
      i->cv.notify_one();
    }
  } release{impl_.get()};
  Attempt a;
  int attempts = 0;
  for (int k = 0; k <= o.max_retries; ++k) {
    if (k > 0) {
      const double wait = std::min(8.0, o.backoff_s * static_cast<double>(1 << std::min(k - 1, 10)));
      std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }
    ++attempts;
    a = impl_->attempt(body);
    if (a.ok || !a.retryable) break;
  }
  if (!a.ok)
    throw LlmError("LLM " + impl_->url.origin + impl_->url.path + " failed after " + std::to_string(attempts) +
                   " attempt(s): " + a.error);
  if (!cache_file.empty()) {
    std::error_code ec;
    fs::create_directories(o.cache_dir, ec);
    nlohmann::ordered_json entry = {{"request", req}, {"content", a.content}};
    write_file_atomic(cache_file, entry.dump(1) + "\n");
  }
  return {a.content, false, attempts};
}

std::vector<LlmClient::BatchResult> LlmClient::chat_batch(const std::vector<std::vector<ChatMessage>>& requests) const {
  std::vector<BatchResult> out(requests.size());
  std::mutex mu;
  std::size_t next = 0;
  auto worker = [&] {
    for (;;) {
      std::size_t i;
      {
        std::lock_guard<std::mutex> lk(mu);
        if (next >= requests.size()) return;
        i = next++;
      }
      try {
        out[i].reply = chat(requests[i]);
      } catch (const Error& e) {
        out[i].error = e.what();
      }
    }
  };
  const int n = std::max(1, std::min<int>(impl_->o.max_concurrency, static_cast<int>(requests.size())));
  std::vector<std::thread> threads;
  for (int t = 0; t < n; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  return out;
}

}  // namespace oad2d::detect
