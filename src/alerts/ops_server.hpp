#pragma once
// OpsServer: the operations HTTP endpoints of `oad2d watch`, on its own thread (cpp-httplib).
// It owns no state: every request asks the provider for the cameras and the metrics text.
//
//   GET /                          status page, text/html; charset=utf-8 (render_status_page):
//                                  a card per camera with its figures, last frame and recent
//                                  events; refreshes itself (<meta http-equiv="refresh">); no
//                                  JavaScript; every text HTML-escaped.
//   GET /health                    {"status": "ok"|"degraded", "cameras": {name: state, ...}};
//                                  200 when every camera is "online" or "ended", else 503.
//   GET /metrics                   provider.metrics_text(), text/plain; version=0.0.4.
//   GET /events                    JSON array of every camera's recent events, newest first.
//   GET /cameras/<name>/frame.jpg  the camera's last frame (image/jpeg); 404 for an unknown
//                                  camera or one with no frame yet. <name> is URL-decoded.
//   anything else                  404; a method other than GET/HEAD: 405.
// Every answer carries Content-Security-Policy "default-src 'none'; img-src 'self';
// style-src 'unsafe-inline'", X-Content-Type-Options: nosniff, X-Frame-Options: DENY and
// Cache-Control: no-store. A provider that throws gives 500 with the message.
//
//   OpsProvider p;
//   p.cameras = [&] { return watcher.camera_views(); };
//   p.metrics_text = [&] { return metrics.prometheus_text(); };
//   OpsServer server({"127.0.0.1", 8787, 2}, p);   // http://127.0.0.1:8787/
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/core/text_encoding.hpp"

namespace oad2d::alerts {

struct CameraView {              // what the status page and /health show of one camera
  std::string name, source, state;   // state: "starting" | "online" | "reconnecting" | "offline" | "ended"
  double fps = 0;                    // frames per second processed, recent
  std::int64_t frames = 0, dropped = 0;
  int people = 0, open_events = 0;
  double last_frame_age_s = -1;      // seconds since the last frame (−1: none yet)
  std::string last_error;
  std::string last_frame_jpeg;       // latest frame with skeletons drawn (JPEG bytes; "" none)
  std::vector<nlohmann::json> recent_events;  // newest first, alert_json(..., false) objects
};

struct OpsProvider {
  std::function<std::vector<CameraView>()> cameras;  // unset = no cameras
  std::function<std::string()> metrics_text;         // Prometheus text; unset = ""
};

struct OpsServerOptions {
  std::string bind = "127.0.0.1";
  int port = 8787;    // 0 = any free port (see OpsServer::port())
  int refresh_s = 2;  // the status page reloads itself every refresh_s seconds (0: never)
};

class OpsServer {
 public:
  // Binds and starts serving on a thread. Throws InputError naming bind:port when the address
  // cannot be bound (in use, not local), UsageError for a port outside 0..65535 or a negative
  // refresh_s. A port held by another listener is an error (no SO_REUSEPORT).
  OpsServer(OpsServerOptions options, OpsProvider provider);
  ~OpsServer();  // stop()
  OpsServer(const OpsServer&) = delete;
  OpsServer& operator=(const OpsServer&) = delete;

  int port() const;  // the bound port (useful with port 0)
  void stop();       // stops listening and joins the thread; idempotent

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

using oad2d::html_escape;  // core/text_encoding.hpp

// Throws InputError ("ops server: cannot listen on bind:port: ...") when bind:port cannot be
// bound now: watch checks it before loading its models, so that a port in use fails at once.
void check_port_free(const std::string& bind, int port);

// The status page of the cameras (a pure function of its inputs; GET / serves it).
std::string render_status_page(const std::vector<CameraView>& cameras, int refresh_s);

// 200 and {"status": "ok", ...} when every camera is "online" or "ended", else 503 and
// "degraded" (GET /health's body and status code).
nlohmann::ordered_json health_json(const std::vector<CameraView>& cameras, int* http_status);

}  // namespace oad2d::alerts
