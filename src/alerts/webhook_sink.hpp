#pragma once
// WebhookSink: POSTs every alert as JSON (alert_json(event, embed_snapshot), Content-Type
// application/json) to one http:// or https:// URL, in publish order, from its own thread.
//
//   Input:  publish(event) from any thread; it queues a copy and returns at once (never waits
//           for the network). The queue holds max_queue events; beyond it the oldest waiting
//           one is dropped (stats().dropped).
//   Output: one POST per event. 2xx = sent. 5xx, 408, 429, connection errors, TLS handshake
//           errors and timeouts are retried max_retries times with exponential back-off
//           (backoff_initial_s, x2 per retry, at most backoff_max_s; a 429/503 Retry-After in
//           seconds is honoured up to backoff_max_s), then the event is failed. Any other
//           answer (4xx, 3xx, a certificate that does not verify) fails it at once.
//           stats().last_error names the URL (query string hidden) and the reason in words:
//           "HTTP 500", "timed out", "connection refused", "certificate verify failed: ...".
//   Logs:   one spdlog warning when deliveries start failing, one info when they work again;
//           the retries in between are debug messages.
//   HTTPS:  the server certificate is always verified, against ca_file or the system bundle
//           /etc/ssl/certs/ca-certificates.crt, and its name against the URL's host.
//
// Shutdown: flush(t) waits up to t seconds for the queue to drain, then stops — what is still
// queued is counted failed, a back-off sleep is cut short and an attempt under way is aborted
// (its socket shut; one still connecting ends within connect_timeout_s). The destructor is
// flush(0). After flush, publish() only counts the event dropped.
//
//   WebhookOptions o;
//   o.url = "https://alerts.example.org/hook";
//   o.headers = {{"Authorization", "Bearer " + token}};
//   WebhookSink sink(o);
//   sink.publish(event);
//   ...
//   sink.flush(5);
//
// Invariant: sent + failed + dropped + queued = events published.
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "oad2d/alerts/sink.hpp"

namespace oad2d::alerts {

struct WebhookOptions {
  std::string url;                         // http://host[:port]/path or https://...
  double connect_timeout_s = 3, read_timeout_s = 5, write_timeout_s = 5;
  int max_retries = 4;                     // after the first try
  double backoff_initial_s = 0.5, backoff_max_s = 30;  // exponential between retries (x2)
  std::size_t max_queue = 64;              // beyond it the oldest waiting event is dropped (counted)
  std::string ca_file;                     // https: CA bundle; "" = /etc/ssl/certs/ca-certificates.crt
  bool embed_snapshot = true;              // alert_json(event, embed_snapshot)
  std::vector<std::pair<std::string, std::string>> headers;  // extra request headers, e.g. Authorization
};

// The parts of a webhook URL. Throws UsageError (naming the URL) for a malformed one: no or
// another scheme than http/https, no host, a port outside 1..65535, user:password@ (put
// credentials in headers), spaces or control characters.
struct WebhookUrl {
  std::string scheme;   // "http" | "https" (lower case)
  std::string host;     // as written; an IPv6 literal keeps its brackets
  int port = 0;         // explicit, or 80 / 443
  std::string target;   // path and query, "/" when none; the fragment is dropped
  std::string origin() const;  // scheme://host:port
  std::string shown() const;   // for messages: scheme://host[:port]/path (a default port left out), a query as "?..."
};
WebhookUrl parse_webhook_url(const std::string& url);

// The wait before retry number `retry` (1 = the first retry): backoff_initial_s * 2^(retry-1),
// at most backoff_max_s.
double webhook_backoff_s(const WebhookOptions& options, int retry);

// Whether an HTTP status is worth retrying: 5xx, 408 and 429.
bool webhook_status_retryable(int status);

class WebhookSink : public AlertSink {
 public:
  // Throws UsageError for a malformed URL, bad numbers (timeouts ≤ 0, negative retries or
  // back-off, max_queue 0), a header with an empty name or a line break, or a ca_file that
  // does not exist. Opens no connection.
  explicit WebhookSink(WebhookOptions options);
  ~WebhookSink() override;  // flush(0), then the worker is joined
  WebhookSink(const WebhookSink&) = delete;
  WebhookSink& operator=(const WebhookSink&) = delete;

  std::string name() const override { return "webhook"; }
  void publish(const AlertEvent& event) override;
  void flush(double timeout_s) override;
  SinkStats stats() const override;  // queued counts the event being delivered too

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace oad2d::alerts
