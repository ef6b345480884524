// Webhook alert sink over cpp-httplib (contract in webhook_sink.hpp).
#include "oad2d/alerts/webhook_sink.hpp"

#include <httplib.h>
#include <openssl/x509_vfy.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"

namespace oad2d::alerts {

namespace {

constexpr const char* kDefaultCaBundle = "/etc/ssl/certs/ca-certificates.crt";

UsageError bad_url(const std::string& url, const std::string& why) {
  return UsageError("webhook URL '" + url + "': " + why);
}

int parse_port(const std::string& url, const std::string& text) {
  if (text.empty() || text.size() > 5 || !std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); }))
    throw bad_url(url, "the port '" + text + "' is not a number");
  const int port = std::stoi(text);
  if (port < 1 || port > 65535) throw bad_url(url, "the port " + text + " is outside 1..65535");
  return port;
}

// host[:port] of the authority part into u.
void parse_authority(const std::string& url, const std::string& authority, WebhookUrl& u) {
  if (authority.empty()) throw bad_url(url, "no host");
  if (authority.find('@') != std::string::npos)
    throw bad_url(url, "user:password@ is not supported; send credentials in a header (Authorization)");
  std::string port_text;
  if (authority.front() == '[') {
    const auto close = authority.find(']');
    if (close == std::string::npos || close == 1) throw bad_url(url, "an IPv6 host needs [address]");
    u.host = authority.substr(0, close + 1);
    const std::string rest = authority.substr(close + 1);
    if (!rest.empty() && rest.front() != ':') throw bad_url(url, "junk after the IPv6 host");
    if (!rest.empty()) port_text = rest.substr(1);
    if (!rest.empty() && port_text.empty()) throw bad_url(url, "an empty port");
  } else {
    const auto colon = authority.find(':');
    u.host = authority.substr(0, colon);
    if (colon != std::string::npos) {
      port_text = authority.substr(colon + 1);
      if (port_text.empty()) throw bad_url(url, "an empty port");
    }
  }
  if (u.host.empty()) throw bad_url(url, "no host");
  u.port = port_text.empty() ? (u.scheme == "https" ? 443 : 80) : parse_port(url, port_text);
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

// Outcome of one POST.
struct Attempt {
  bool ok = false;
  bool retryable = false;
  std::string error;          // the reason in words
  double retry_after_s = -1;  // a Retry-After the server asked for
};

std::string verify_reason(long code) {
  switch (code) {
    case X509_V_OK: return "the host name does not match the certificate";
    case X509_V_ERR_DEPTH_ZERO_SELF_SIGNED_CERT: return "self-signed certificate";
    case X509_V_ERR_SELF_SIGNED_CERT_IN_CHAIN: return "self-signed certificate in the chain";
    case X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY: return "unknown issuer (not in the CA bundle)";
    case X509_V_ERR_UNABLE_TO_VERIFY_LEAF_SIGNATURE: return "cannot verify the leaf certificate";
    case X509_V_ERR_CERT_HAS_EXPIRED: return "certificate expired";
    case X509_V_ERR_CERT_NOT_YET_VALID: return "certificate not yet valid";
    case X509_V_ERR_HOSTNAME_MISMATCH:
    case X509_V_ERR_IP_ADDRESS_MISMATCH: return "the host name does not match the certificate";
    default: return "X509 verify error " + std::to_string(code);
  }
}

void check_options(const WebhookOptions& o) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(o.connect_timeout_s) || !positive(o.read_timeout_s) || !positive(o.write_timeout_s))
    throw UsageError("webhook: the connect / read / write timeouts must be positive seconds");
  if (o.max_retries < 0 || o.max_retries > 1000) throw UsageError("webhook: max_retries must be in 0..1000");
  if (!std::isfinite(o.backoff_initial_s) || o.backoff_initial_s < 0 || !std::isfinite(o.backoff_max_s) ||
      o.backoff_max_s < o.backoff_initial_s)
    throw UsageError("webhook: back-off must satisfy 0 <= backoff_initial_s <= backoff_max_s (finite seconds)");
  if (o.max_queue < 1) throw UsageError("webhook: max_queue must be at least 1");
  for (const auto& [key, value] : o.headers) {
    const auto bad = [](const std::string& s) {
      return std::any_of(s.begin(), s.end(), [](unsigned char c) { return c < 0x20 && c != '\t'; });
    };
    if (key.empty() || bad(key) || bad(value) || key.find(':') != std::string::npos || key.find(' ') != std::string::npos)
      throw UsageError("webhook: header '" + key + "' has an empty or invalid name or a control character");
  }
  std::error_code ec;
  if (!o.ca_file.empty() && !std::filesystem::is_regular_file(o.ca_file, ec))
    throw UsageError("webhook: CA file '" + o.ca_file + "' does not exist");
}

void set_timeout(double s, const std::function<void(time_t, time_t)>& set) {
  const auto sec = static_cast<time_t>(s);
  set(sec, static_cast<time_t>((s - static_cast<double>(sec)) * 1e6));
}

}  // namespace

std::string WebhookUrl::origin() const { return scheme + "://" + host + ":" + std::to_string(port); }

std::string WebhookUrl::shown() const {
  const auto q = target.find('?');
  const bool default_port = port == (scheme == "https" ? 443 : 80);
  const std::string base = default_port ? scheme + "://" + host : origin();
  return base + (q == std::string::npos ? target : target.substr(0, q) + "?...");
}

WebhookUrl parse_webhook_url(const std::string& url) {
  if (url.empty()) throw UsageError("webhook: no URL given");
  if (std::any_of(url.begin(), url.end(), [](unsigned char c) { return c <= 0x20 || c == 0x7f; }))
    throw bad_url(url, "spaces or control characters (percent-encode them)");
  const auto sep = url.find("://");
  if (sep == std::string::npos) throw bad_url(url, "no scheme (http:// or https://)");
  WebhookUrl u;
  u.scheme = url.substr(0, sep);
  std::transform(u.scheme.begin(), u.scheme.end(), u.scheme.begin(), [](unsigned char c) { return std::tolower(c); });
  if (u.scheme != "http" && u.scheme != "https") throw bad_url(url, "the scheme must be http or https");
  std::string rest = url.substr(sep + 3);
  rest = rest.substr(0, rest.find('#'));
  const auto end = rest.find_first_of("/?");
  parse_authority(url, rest.substr(0, end), u);
  u.target = end == std::string::npos ? "/" : rest.substr(end);
  if (u.target.front() == '?') u.target = "/" + u.target;
  return u;
}

double webhook_backoff_s(const WebhookOptions& o, int retry) {
  if (retry < 1) return 0;
  const double wait = o.backoff_initial_s * std::pow(2.0, std::min(retry - 1, 60));
  return std::min(o.backoff_max_s, wait);
}

bool webhook_status_retryable(int status) { return status >= 500 || status == 408 || status == 429; }

struct WebhookSink::Impl {
  WebhookOptions o;
  WebhookUrl url;
  mutable std::mutex mu;
  std::condition_variable work_cv;  // the worker: new work or stop
  std::condition_variable idle_cv;  // flush: the queue drained
  std::deque<AlertEvent> queue;
  bool busy = false;                // an event is being delivered
  bool stopping = false;            // flushed: no new work, no more retries
  SinkStats stats;
  httplib::Client* current = nullptr;  // the attempt under way (flush aborts it)
  bool failing = false;             // in a failure episode (logging)
  std::int64_t failed_in_episode = 0;
  std::mutex join_mu;
  std::thread worker;

  void run();
  void deliver(const AlertEvent& event);
  Attempt attempt(const std::string& body);
  Attempt describe_failure(const httplib::Result& res, int err_no, double elapsed_s, long verify) const;
  bool sleep_unless_stopped(double seconds);
  void note_result(bool ok, const std::string& error, int attempts);
};

void WebhookSink::Impl::run() {
  for (;;) {
    AlertEvent event;
    {
      std::unique_lock<std::mutex> lk(mu);
      work_cv.wait(lk, [&] { return stopping || !queue.empty(); });
      if (stopping) return;  // flush counted what was left
      event = std::move(queue.front());
      queue.pop_front();
      busy = true;
    }
    deliver(event);
    {
      std::lock_guard<std::mutex> lk(mu);
      busy = false;
    }
    idle_cv.notify_all();
  }
}

bool WebhookSink::Impl::sleep_unless_stopped(double seconds) {
  std::unique_lock<std::mutex> lk(mu);
  return !work_cv.wait_for(lk, std::chrono::duration<double>(seconds), [&] { return stopping; });
}

void WebhookSink::Impl::deliver(const AlertEvent& event) {
  const std::string body = json_text(alert_json(event, o.embed_snapshot));
  Attempt a;
  int attempts = 0;
  for (int k = 0; k <= o.max_retries; ++k) {
    if (k > 0) {
      double wait = webhook_backoff_s(o, k);
      if (a.retry_after_s > 0) wait = std::max(wait, std::min(a.retry_after_s, o.backoff_max_s));
      spdlog::debug("webhook {}: {}; retry {} of {} in {:.2f} s", url.shown(), a.error, k, o.max_retries, wait);
      if (!sleep_unless_stopped(wait)) {
        a.error += "; not retried, the sink was shut down";
        break;
      }
    }
    ++attempts;
    a = attempt(body);
    if (a.ok || !a.retryable || k == o.max_retries) break;
    std::lock_guard<std::mutex> lk(mu);
    if (!failing) {
      failing = true;
      spdlog::warn("webhook {}: {}; retrying up to {} time(s) (further failures are logged at debug level until "
                   "a delivery succeeds)", url.shown(), a.error, o.max_retries - k);
    }
  }
  note_result(a.ok, a.error, attempts);
}

void WebhookSink::Impl::note_result(bool ok, const std::string& error, int attempts) {
  std::lock_guard<std::mutex> lk(mu);
  if (ok) {
    ++stats.sent;
    if (failing) spdlog::info("webhook {}: delivering again ({} event(s) failed meanwhile)", url.shown(), failed_in_episode);
    failing = false;
    failed_in_episode = 0;
    return;
  }
  ++stats.failed;
  ++failed_in_episode;
  stats.last_error = "webhook " + url.shown() + ": " + error + " (event given up after " + std::to_string(attempts) +
                     " attempt(s))";
  if (!failing) spdlog::warn("{}", stats.last_error);
  else spdlog::debug("{}", stats.last_error);
  failing = true;
}

Attempt WebhookSink::Impl::attempt(const std::string& body) {
  httplib::Client cli(url.origin());
  set_timeout(o.connect_timeout_s, [&](time_t s, time_t us) { cli.set_connection_timeout(s, us); });
  set_timeout(o.read_timeout_s, [&](time_t s, time_t us) { cli.set_read_timeout(s, us); });
  set_timeout(o.write_timeout_s, [&](time_t s, time_t us) { cli.set_write_timeout(s, us); });
  if (url.scheme == "https") {
    cli.set_ca_cert_path(o.ca_file.empty() ? kDefaultCaBundle : o.ca_file);
    cli.enable_server_certificate_verification(true);
  }
  httplib::Headers headers;
  for (const auto& [key, value] : o.headers) headers.emplace(key, value);
  {
    std::lock_guard<std::mutex> lk(mu);
    if (stopping) return {false, false, "not sent, the sink was shut down", -1};
    current = &cli;
  }
  const auto t0 = std::chrono::steady_clock::now();
  errno = 0;
  auto res = cli.Post(url.target.c_str(), headers, body, "application/json");
  const int err_no = errno;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    std::lock_guard<std::mutex> lk(mu);
    current = nullptr;
  }
  if (res && res->status >= 200 && res->status < 300) return {true, false, "", -1};
  return describe_failure(res, err_no, elapsed, res ? 0 : cli.get_openssl_verify_result());
}

Attempt WebhookSink::Impl::describe_failure(const httplib::Result& res, int err_no, double elapsed_s, long verify) const {
  Attempt a;
  if (res) {
    a.retryable = webhook_status_retryable(res->status);
    a.error = "HTTP " + std::to_string(res->status);
    std::string snippet = res->body.substr(0, 120);
    std::replace_if(snippet.begin(), snippet.end(), [](unsigned char c) { return c < 0x20; }, ' ');
    if (!snippet.empty()) a.error += " (" + snippet + ")";
    const std::string retry_after = res->get_header_value("Retry-After");
    if (!retry_after.empty() && std::all_of(retry_after.begin(), retry_after.end(), [](unsigned char c) { return std::isdigit(c); }) && retry_after.size() < 9)
      a.retry_after_s = std::stod(retry_after);
    return a;
  }
  a.retryable = true;
  switch (res.error()) {
    case httplib::Error::Connection:
      if (err_no == ECONNREFUSED) a.error = "connection refused";
      else if (err_no != 0 && err_no != EINPROGRESS) a.error = std::string("cannot connect: ") + std::strerror(err_no);
      else a.error = "cannot connect (connection refused, host unreachable or unknown)";
      break;
    case httplib::Error::ConnectionTimeout: a.error = "connect timed out after " + seconds_text(o.connect_timeout_s); break;
    case httplib::Error::Read:
      a.error = elapsed_s >= 0.9 * o.read_timeout_s ? "timed out: no answer within " + seconds_text(o.read_timeout_s)
                                                    : "the connection closed before an answer";
      break;
    case httplib::Error::Write: a.error = "sending the request failed or timed out"; break;
    case httplib::Error::SSLConnection: a.error = "TLS handshake failed"; break;
    case httplib::Error::SSLLoadingCerts:
      a.retryable = false;
      a.error = "cannot load the CA bundle " + (o.ca_file.empty() ? std::string(kDefaultCaBundle) : o.ca_file);
      break;
    case httplib::Error::SSLServerVerification:
      a.retryable = false;
      a.error = "certificate verify failed: " + verify_reason(verify);
      break;
    case httplib::Error::Canceled: a.error = "aborted at shutdown"; break;
    default: a.error = httplib::to_string(res.error());
  }
  return a;
}

WebhookSink::WebhookSink(WebhookOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->url = parse_webhook_url(options.url);
  check_options(options);
  impl_->o = std::move(options);
  impl_->worker = std::thread([impl = impl_.get()] { impl->run(); });
}

WebhookSink::~WebhookSink() { flush(0); }

void WebhookSink::publish(const AlertEvent& event) {
  {
    std::lock_guard<std::mutex> lk(impl_->mu);
    if (impl_->stopping) {
      ++impl_->stats.dropped;
      return;
    }
    if (impl_->queue.size() >= impl_->o.max_queue) {
      impl_->queue.pop_front();
      ++impl_->stats.dropped;
    }
    impl_->queue.push_back(event);
  }
  impl_->work_cv.notify_one();
}

void WebhookSink::flush(double timeout_s) {
  auto& i = *impl_;
  {
    std::unique_lock<std::mutex> lk(i.mu);
    const double wait = timeout_s > 0 ? std::min(timeout_s, 1e6) : 0.0;  // NaN → 0, inf → 11 days
    i.idle_cv.wait_for(lk, std::chrono::duration<double>(wait), [&] { return i.queue.empty() && !i.busy; });
    i.stopping = true;
    if (!i.queue.empty()) {
      i.stats.failed += static_cast<std::int64_t>(i.queue.size());
      i.stats.last_error = "webhook " + i.url.shown() + ": " + std::to_string(i.queue.size()) +
                           " queued event(s) not delivered at shutdown";
      spdlog::warn("{}", i.stats.last_error);
      i.queue.clear();
    }
    if (i.current != nullptr) i.current->stop();
  }
  i.work_cv.notify_all();
  std::lock_guard<std::mutex> join_lock(i.join_mu);
  if (i.worker.joinable() && i.worker.get_id() != std::this_thread::get_id()) i.worker.join();
}

SinkStats WebhookSink::stats() const {
  std::lock_guard<std::mutex> lk(impl_->mu);
  SinkStats s = impl_->stats;
  s.queued = static_cast<std::int64_t>(impl_->queue.size()) + (impl_->busy ? 1 : 0);
  return s;
}

}  // namespace oad2d::alerts
