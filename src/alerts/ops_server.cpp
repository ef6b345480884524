// Operations HTTP endpoints and status page of `oad2d watch` (contract in ops_server.hpp).
#include "oad2d/alerts/ops_server.hpp"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <sstream>
#include <thread>

#include "oad2d/alerts/alert.hpp"
#include "oad2d/core/error.hpp"

namespace oad2d::alerts {

namespace {

constexpr const char* kCsp = "default-src 'none'; img-src 'self'; style-src 'unsafe-inline'";

bool healthy_state(const std::string& state) { return state == "online" || state == "ended"; }

// Percent-encodes everything but RFC 3986's unreserved characters (one path segment).
std::string url_encode_segment(const std::string& s) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// A JSON field as display text: strings as they are, numbers printed, null / missing "".
std::string field_text(const nlohmann::json& j, const char* key) {
  if (!j.is_object()) return "";
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return "";
  if (it->is_string()) return it->get<std::string>();
  return json_text(*it);
}

// "2026-12-25T09:12:03.250Z" → "2026-12-25 09:12:03 UTC"; anything else unchanged.
std::string display_time(const std::string& iso) {
  if (iso.size() < 20 || iso[10] != 'T' || iso.back() != 'Z') return iso;
  return iso.substr(0, 10) + " " + iso.substr(11, 8) + " UTC";
}

// An event's time as a table cell's HTML: the clock time, the date small below it.
std::string time_cell(const std::string& iso) {
  if (iso.size() < 20 || iso[10] != 'T' || iso.back() != 'Z') return html_escape(iso);
  return html_escape(iso.substr(11, 8)) + "<small>" + html_escape(iso.substr(0, 10)) + " UTC</small>";
}

std::string state_class(const std::string& state) {
  for (const char* known : {"starting", "online", "reconnecting", "offline", "ended"})
    if (state == known) return std::string("state-") + known;
  return "state-other";
}

const char* kStyle = R"(
body { font: 14px/1.4 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0; background: #f3f4f6; color: #1f2933; }
header { background: #1f2933; color: #f9fafb; padding: 10px 20px; display: flex; align-items: baseline; gap: 20px; flex-wrap: wrap; }
header h1 { font-size: 18px; margin: 0; }
header a { color: #93c5fd; margin-right: 10px; }
main { display: grid; grid-template-columns: repeat(auto-fill, minmax(520px, 1fr)); gap: 16px; padding: 16px 20px; }
.card { background: #fff; border: 1px solid #d8dde3; border-radius: 8px; padding: 12px 16px; min-width: 0; }
.card h2 { font-size: 17px; margin: 0 0 2px; display: flex; align-items: center; gap: 10px; overflow-wrap: anywhere; }
.source { color: #52606d; margin: 0 0 8px; font-family: ui-monospace, monospace; font-size: 12px; overflow-wrap: anywhere; }
.state { font-size: 12px; font-weight: 600; padding: 2px 8px; border-radius: 10px; background: #e4e7eb; color: #323f4b; }
.state-online { background: #d1fae5; color: #065f46; }
.state-starting, .state-reconnecting { background: #fef3c7; color: #92400e; }
.state-offline { background: #fee2e2; color: #991b1b; }
.frame { width: 100%; height: auto; border-radius: 4px; background: #111; display: block; }
.noframe { height: 120px; border-radius: 4px; background: #e4e7eb; color: #52606d; display: flex; align-items: center; justify-content: center; }
dl { display: grid; grid-template-columns: repeat(3, 1fr); gap: 6px 10px; margin: 10px 0; }
dl div { background: #f8fafc; border-radius: 4px; padding: 4px 8px; }
dt { font-size: 11px; color: #616e7c; text-transform: uppercase; letter-spacing: .03em; }
dd { margin: 0; font-size: 16px; font-variant-numeric: tabular-nums; }
.error { background: #fff1f2; border-left: 3px solid #e11d48; padding: 4px 8px; margin: 8px 0; overflow-wrap: anywhere; }
.events { overflow-x: auto; }
table { width: 100%; border-collapse: collapse; font-size: 13px; }
th { text-align: left; color: #616e7c; font-weight: 600; border-bottom: 1px solid #d8dde3; padding: 4px 6px; }
td { border-bottom: 1px solid #eef0f3; padding: 4px 6px; vertical-align: top; }
td.num, td.cond { font-variant-numeric: tabular-nums; white-space: nowrap; }
td.text { overflow-wrap: break-word; min-width: 8em; }
small { display: block; color: #7b8794; font-size: 11px; }
tr.alert td.cond { color: #b91c1c; font-weight: 600; }
.muted { color: #7b8794; }
)";

void render_figures(std::ostringstream& h, const CameraView& c) {
  auto figure = [&](const char* label, const std::string& value) {
    h << "<div><dt>" << label << "</dt><dd>" << html_escape(value) << "</dd></div>";
  };
  h << "<dl>";
  figure("fps", format("%.1f", c.fps));
  figure("frames", std::to_string(c.frames));
  figure("dropped", std::to_string(c.dropped));
  figure("people", std::to_string(c.people));
  figure("open events", std::to_string(c.open_events));
  figure("last frame", c.last_frame_age_s < 0 ? "none yet" : format("%.1f s ago", c.last_frame_age_s));
  h << "</dl>\n";
}

void render_events(std::ostringstream& h, const CameraView& c) {
  if (c.recent_events.empty()) {
    h << "<p class=\"muted\">No events yet.</p>\n";
    return;
  }
  h << "<div class=\"events\"><table><thead><tr><th>time</th><th>event</th><th>person</th><th>condition</th><th>confidence</th>"
       "<th>explanation</th></tr></thead><tbody>\n";
  for (const auto& e : c.recent_events) {
    const std::string type = field_text(e, "type");
    std::string event = html_escape(type);
    const std::string reason = field_text(e, "close_reason");
    if (!reason.empty()) event += "<small>" + html_escape(reason) + "</small>";
    const auto conf = e.is_object() ? e.find("confidence") : e.end();
    const std::string confidence = conf != e.end() && conf->is_number() ? format("%.2f", conf->get<double>()) : "\u2014";
    h << "<tr class=\"" << (type == "alert" ? "alert" : "other") << "\"><td class=\"num\">"
      << time_cell(field_text(e, "time")) << "</td><td>" << event << "</td><td class=\"num\">"
      << html_escape(field_text(e, "person")) << "</td><td class=\"cond\">" << html_escape(field_text(e, "condition"))
      << "</td><td class=\"num\">" << confidence << "</td><td class=\"text\">" << html_escape(field_text(e, "explanation"))
      << "</td></tr>\n";
  }
  h << "</tbody></table></div>\n";
}

void render_card(std::ostringstream& h, const CameraView& c) {
  const std::string name = html_escape(c.name);
  h << "<section class=\"card\">\n<h2>" << name << " <span class=\"state " << state_class(c.state) << "\">"
    << html_escape(c.state) << "</span></h2>\n<p class=\"source\">" << html_escape(c.source) << "</p>\n";
  if (c.last_frame_jpeg.empty())
    h << "<div class=\"noframe\">no frame yet</div>\n";
  else
    h << "<img class=\"frame\" src=\"/cameras/" << html_escape(url_encode_segment(c.name))
      << "/frame.jpg\" alt=\"last frame of " << name << "\">\n";
  render_figures(h, c);
  if (!c.last_error.empty()) h << "<p class=\"error\">Last error: " << html_escape(c.last_error) << "</p>\n";
  render_events(h, c);
  h << "</section>\n";
}

// Every camera's recent events, newest first (ISO-8601 UTC times sort as text).
nlohmann::json all_events(const std::vector<CameraView>& cameras) {
  std::vector<nlohmann::json> events;
  for (const auto& c : cameras) events.insert(events.end(), c.recent_events.begin(), c.recent_events.end());
  std::stable_sort(events.begin(), events.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return field_text(a, "time") > field_text(b, "time");
  });
  return nlohmann::json(events);
}

}  // namespace

void check_port_free(const std::string& bind, int port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string where = bind + ":" + std::to_string(port);
  if (::getaddrinfo(bind.c_str(), std::to_string(port).c_str(), &hints, &found) != 0 || found == nullptr)
    throw InputError("ops server: cannot listen on " + where + ": unknown address");
  const int fd = ::socket(found->ai_family, found->ai_socktype, found->ai_protocol);
  int one = 1;
  if (fd >= 0) ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const bool ok = fd >= 0 && ::bind(fd, found->ai_addr, found->ai_addrlen) == 0;
  const int err = errno;
  if (fd >= 0) ::close(fd);
  ::freeaddrinfo(found);
  if (!ok) throw InputError("ops server: cannot listen on " + where + ": " + std::strerror(err));
}

std::string render_status_page(const std::vector<CameraView>& cameras, int refresh_s) {
  std::ostringstream h;
  int healthy = 0;
  for (const auto& c : cameras) healthy += healthy_state(c.state) ? 1 : 0;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
  if (refresh_s > 0) h << "<meta http-equiv=\"refresh\" content=\"" << refresh_s << "\">\n";
  h << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>oad2d watch: "
    << cameras.size() << " camera(s)</title>\n<style>" << kStyle << "</style></head>\n<body>\n<header><h1>oad2d watch"
    << "</h1><span>" << cameras.size() << " camera(s), " << healthy << " healthy</span><span>updated "
    << html_escape(display_time(iso8601_utc(unix_now()))) << "</span><span><a href=\"/health\">health</a>"
    << "<a href=\"/metrics\">metrics</a><a href=\"/events\">events</a></span></header>\n<main>\n";
  if (cameras.empty()) h << "<p class=\"muted\">No cameras.</p>\n";
  for (const auto& c : cameras) render_card(h, c);
  h << "</main>\n</body></html>\n";
  return h.str();
}

nlohmann::ordered_json health_json(const std::vector<CameraView>& cameras, int* http_status) {
  nlohmann::ordered_json states = nlohmann::ordered_json::object();
  bool ok = true;
  for (const auto& c : cameras) {
    states[c.name] = c.state;
    ok = ok && healthy_state(c.state);
  }
  if (http_status != nullptr) *http_status = ok ? 200 : 503;
  return {{"status", ok ? "ok" : "degraded"}, {"cameras", states}};
}

struct OpsServer::Impl {
  OpsServerOptions o;
  OpsProvider provider;
  httplib::Server srv;
  std::thread thread;
  std::atomic<bool> listen_returned{false};
  int port = 0;
  std::mutex stop_mu;
  bool stopped = false;

  std::vector<CameraView> cameras() const { return provider.cameras ? provider.cameras() : std::vector<CameraView>{}; }
  void add_routes();
};

namespace {

// A handler whose exceptions (from the provider) become a 500 naming them.
httplib::Server::Handler guarded(std::function<void(const httplib::Request&, httplib::Response&)> f) {
  return [f = std::move(f)](const httplib::Request& req, httplib::Response& res) {
    try {
      f(req, res);
    } catch (const std::exception& e) {
      res.status = 500;
      res.set_content(std::string("the status provider failed: ") + e.what() + "\n", "text/plain; charset=utf-8");
    }
  };
}

}  // namespace

void OpsServer::Impl::add_routes() {
  srv.Get("/", guarded([this](const httplib::Request&, httplib::Response& res) {
    res.set_content(render_status_page(cameras(), o.refresh_s), "text/html; charset=utf-8");
  }));
  srv.Get("/health", guarded([this](const httplib::Request&, httplib::Response& res) {
    int status = 200;
    const auto body = health_json(cameras(), &status);
    res.status = status;
    res.set_content(json_text(body) + "\n", "application/json");
  }));
  srv.Get("/metrics", guarded([this](const httplib::Request&, httplib::Response& res) {
    res.set_content(provider.metrics_text ? provider.metrics_text() : std::string(), "text/plain; version=0.0.4");
  }));
  srv.Get("/events", guarded([this](const httplib::Request&, httplib::Response& res) {
    res.set_content(json_text(all_events(cameras())) + "\n", "application/json");
  }));
  srv.Get(R"(/cameras/(.+)/frame\.jpg)", guarded([this](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];  // httplib has URL-decoded the path
    for (const auto& c : cameras()) {
      if (c.name != name || c.last_frame_jpeg.empty()) continue;
      res.set_content(c.last_frame_jpeg, "image/jpeg");
      return;
    }
    res.status = 404;
    res.set_content("no frame of camera '" + name + "'\n", "text/plain; charset=utf-8");
  }));
  srv.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    if (req.method == "GET" || req.method == "HEAD") return httplib::Server::HandlerResponse::Unhandled;
    res.status = 405;
    res.set_header("Allow", "GET, HEAD");
    res.set_content("method not allowed\n", "text/plain; charset=utf-8");
    return httplib::Server::HandlerResponse::Handled;
  });
  srv.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) res.set_content(res.status == 404 ? "not found\n" : "error\n", "text/plain; charset=utf-8");
  });
}

OpsServer::OpsServer(OpsServerOptions options, OpsProvider provider) : impl_(std::make_unique<Impl>()) {
  if (options.port < 0 || options.port > 65535) throw UsageError("ops server: port " + std::to_string(options.port) + " is outside 0..65535");
  if (options.refresh_s < 0) throw UsageError("ops server: refresh_s must be >= 0");
  auto& i = *impl_;
  i.o = std::move(options);
  i.provider = std::move(provider);
  i.add_routes();
  i.srv.set_default_headers({{"Content-Security-Policy", kCsp},
                             {"X-Content-Type-Options", "nosniff"},
                             {"X-Frame-Options", "DENY"},
                             {"Cache-Control", "no-store"}});
  // SO_REUSEADDR (a restart binds again at once) but not httplib's SO_REUSEPORT: a port held
  // by another listener must be an error, not two servers sharing it.
  i.srv.set_socket_options([](int sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  i.srv.set_keep_alive_timeout(2);
  i.srv.set_read_timeout(5);
  i.srv.set_write_timeout(5);
  i.srv.set_payload_max_length(64 * 1024);
  i.srv.new_task_queue = [] { return new httplib::ThreadPool(4); };
  errno = 0;
  const bool bound = i.o.port == 0 ? (i.port = i.srv.bind_to_any_port(i.o.bind)) > 0 : i.srv.bind_to_port(i.o.bind, i.o.port);
  const int err_no = errno;
  if (!bound)
    throw InputError("ops server: cannot listen on " + i.o.bind + ":" + std::to_string(i.o.port) +
                     (err_no != 0 ? std::string(": ") + std::strerror(err_no) : std::string()));
  if (i.o.port != 0) i.port = i.o.port;
  i.thread = std::thread([impl = impl_.get()] {
    impl->srv.listen_after_bind();
    impl->listen_returned = true;
  });
  // stop() before the accept loop runs would not end it: wait until it does (bounded).
  for (int k = 0; k < 5000 && !i.srv.is_running() && !i.listen_returned; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

OpsServer::~OpsServer() { stop(); }

int OpsServer::port() const { return impl_->port; }

void OpsServer::stop() {
  std::lock_guard<std::mutex> lk(impl_->stop_mu);
  if (impl_->stopped) return;
  impl_->stopped = true;
  // Server::stop() acts only once the accept loop runs: repeat it until the loop has ended.
  while (impl_->thread.joinable() && !impl_->listen_returned) {
    impl_->srv.stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace oad2d::alerts
