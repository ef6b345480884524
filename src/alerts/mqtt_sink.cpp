#include "oad2d/alerts/mqtt_sink.hpp"

#include <mosquitto.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <utility>

#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/runtime.hpp"

namespace oad2d::alerts {

namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

// The thread wakes at least this often while connected: libmosquitto's keepalive (PINGREQ,
// the CONNACK / PINGRESP timeout) only advances when mosquitto_loop_misc runs.
constexpr int kPollMs = 1000;
// Messages handed to libmosquitto and not yet acknowledged. Past it they wait in our queue,
// where the max_queue bound and the drop count apply (libmosquitto's own queue is unbounded).
constexpr std::size_t kMaxInFlight = 64;
// How long the destructor waits for the broker to take "offline" and the DISCONNECT.
constexpr double kGoodbyeTimeoutS = 2.0;

struct Message {
  std::string topic, payload;
  bool retain = false;
  bool counted = true;  // in stats (publish / camera_state), not the sink's own status / discovery
  bool resend = false;  // a small state topic whose latest value is sent again at each connection
};

void init_library_once() {
  static std::once_flag once;
  // No matching mosquitto_lib_cleanup: other sinks may still live, and the process exit frees it.
  std::call_once(once, [] { mosquitto_lib_init(); });
}

bool valid_utf8(const std::string& s) {
  return s.size() < 65536 && mosquitto_validate_utf8(s.c_str(), static_cast<int>(s.size())) == MOSQ_ERR_SUCCESS;
}

void check_prefix(const char* what, const std::string& prefix) {
  if (prefix.empty()) throw UsageError(std::string("mqtt: the ") + what + " is empty");
  if (prefix.find_first_of(std::string("+#\0", 3)) != std::string::npos)
    throw UsageError(std::string("mqtt: the ") + what + " '" + prefix + "' has a wildcard ('+' or '#') or a NUL");
  if (!valid_utf8(prefix)) throw UsageError(std::string("mqtt: the ") + what + " is not valid UTF-8");
}

void validate(const MqttOptions& o) {
  if (o.host.empty()) throw UsageError("mqtt: the broker host is empty");
  if (o.port < 1 || o.port > 65535) throw UsageError("mqtt: port " + std::to_string(o.port) + " is outside 1..65535");
  if (o.qos < 0 || o.qos > 2) throw UsageError("mqtt: qos " + std::to_string(o.qos) + " is not 0, 1 or 2");
  if (o.keepalive_s != 0 && (o.keepalive_s < 5 || o.keepalive_s > 65535))
    throw UsageError("mqtt: keepalive " + std::to_string(o.keepalive_s) + " s is not 0 (off) or 5..65535");
  check_prefix("topic prefix", o.topic_prefix);
  if (o.discovery) check_prefix("discovery prefix", o.discovery_prefix);
  if (o.max_queue < 1) throw UsageError("mqtt: max_queue must be at least 1");
  if (!(o.reconnect_min_s > 0) || !(o.reconnect_max_s >= o.reconnect_min_s) || !std::isfinite(o.reconnect_max_s))
    throw UsageError("mqtt: the reconnection back-off needs 0 < reconnect_min_s <= reconnect_max_s");
  if (o.username.empty() && !o.password.empty()) throw UsageError("mqtt: a password needs a username");
}

std::string default_client_id() {
  const std::string host = oad2d::host_name();
  return "oad2d-" + mqtt_topic_segment(host.empty() ? "host" : host) + "-" + std::to_string(getpid());
}

// libmosquitto's text of an error as a log phrase: "connection refused", not "Connection refused.".
std::string phrase(std::string text) {
  while (!text.empty() && (text.back() == '.' || text.back() == ' ')) text.pop_back();
  if (!text.empty()) text[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(text[0])));
  return text.empty() ? "unknown error" : text;
}

std::string describe(int rc, int saved_errno) {
  // libmosquitto 2.0.11 has no text for it: no CONNACK / PINGRESP within the keepalive.
  if (rc == MOSQ_ERR_KEEPALIVE) return "no answer from the broker within the keepalive";
  if (rc == MOSQ_ERR_ERRNO) return phrase(saved_errno != 0 ? std::strerror(saved_errno) : "connection failed");
  return phrase(mosquitto_strerror(rc));
}


}  // namespace

// ---- Free functions -------------------------------------------------------------------------

std::string mqtt_topic_segment(const std::string& camera) {
  if (camera.empty()) return "_";
  const bool utf8 = valid_utf8(camera);
  std::string out = camera;
  for (char& c : out) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '/' || c == '+' || c == '#' || std::isspace(u) || u < 0x20 || u == 0x7f || (!utf8 && u >= 0x80)) c = '_';
  }
  return out;
}

std::string mqtt_discovery_id(const std::string& camera) {
  if (camera.empty()) return "_";
  std::string out = camera;
  for (char& c : out) {
    const auto u = static_cast<unsigned char>(c);
    if (!(std::isalnum(u) && u < 0x80) && c != '_' && c != '-') c = '_';
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> mqtt_discovery_configs(const MqttOptions& o,
                                                                        const std::string& camera) {
  const std::string id = "oad2d_" + mqtt_discovery_id(camera);
  const std::string base = o.topic_prefix + "/" + mqtt_topic_segment(camera) + "/";
  const Json device = {{"identifiers", Json::array({id})}, {"name", "oad2d " + camera}, {"manufacturer", "oad2d"}};
  Json alarm;
  alarm["name"] = "Alarm";  // Home Assistant shows it after the device name: "oad2d door Alarm"
  alarm["unique_id"] = id + "_alarm";
  alarm["state_topic"] = base + "alarm";
  alarm["payload_on"] = "ON";
  alarm["payload_off"] = "OFF";
  alarm["device_class"] = "safety";
  alarm["availability_topic"] = o.topic_prefix + "/status";
  alarm["json_attributes_topic"] = base + "event";
  alarm["device"] = device;
  Json snapshot;
  snapshot["name"] = "Snapshot";
  snapshot["unique_id"] = id + "_snapshot";
  snapshot["topic"] = base + "snapshot";
  snapshot["availability_topic"] = o.topic_prefix + "/status";
  snapshot["device"] = device;
  return {{o.discovery_prefix + "/binary_sensor/" + id + "/config", json_text(alarm)},
          {o.discovery_prefix + "/camera/" + id + "/config", json_text(snapshot)}};
}

// ---- State shared by the callers, the sink's thread and libmosquitto's callbacks -----------

struct MqttSink::State {
  MqttOptions options;
  std::string where;  // "mqtt host:port", the prefix of every error text
  mosquitto* mosq = nullptr;
  int wake_fd = -1;   // eventfd: publish / flush / stop wake the thread out of poll()
  std::thread thread;
  std::atomic<bool> stopping{false};

  mutable std::mutex mutex;  // guards everything below; never held while calling libmosquitto
  std::condition_variable settled;  // a message left the queue or was acknowledged
  std::deque<Message> pending;
  std::size_t handing = 0;                 // popped from pending, being handed to libmosquitto
  std::unordered_map<int, bool> in_flight; // mid -> counted, awaiting the broker's ack
  std::vector<std::string> cameras;        // those with discovery configs, in order of arrival
  std::map<std::string, std::string> latest;  // resend topics -> latest payload
  bool connected = false;
  bool announce = false;  // online / discovery / latest states are due on this connection
  bool outage = false;    // the current outage was logged (warn once per outage)
  bool warned_drop = false;
  std::int64_t connections = 0;
  SinkStats stats;

  // Only the sink's thread (and the callbacks, which run on it) touches these.
  double backoff_s = 0;
  Clock::time_point next_attempt = Clock::now();
  std::string refusal;  // the broker's CONNACK text, for the disconnect that follows it

  ~State() {
    if (mosq != nullptr) mosquitto_destroy(mosq);
    if (wake_fd >= 0) ::close(wake_fd);
  }

  bool flushed() const { return pending.empty() && handing == 0 && in_flight.empty(); }

  void wake() const {
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(wake_fd, &one, sizeof one);
  }
};

namespace {

using State = MqttSink::State;

// ---- Connection state (the callbacks run on the sink's thread, inside loop_read/write) -----

void record_outage(State& s, const std::string& text) {
  bool first = false;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.connected = false;
    s.stats.last_error = s.where + ": " + text;
    first = !s.outage;
    s.outage = true;
  }
  s.next_attempt = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s.backoff_s));
  if (first)
    spdlog::warn("{}: {}; retrying every {}..{} s, alerts wait in a queue of {}", s.where, text,
                 s.options.reconnect_min_s, s.options.reconnect_max_s, s.options.max_queue);
  else
    spdlog::debug("{}: {} (next attempt in {} s)", s.where, text, s.backoff_s);
  s.backoff_s = std::min(s.backoff_s * 2, s.options.reconnect_max_s);
}

void on_connect(mosquitto*, void* user, int rc) {
  State& s = *static_cast<State*>(user);
  if (rc != 0) {
    s.refusal = phrase(mosquitto_connack_string(rc));  // the disconnect callback follows
    return;
  }
  bool after_outage = false;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.connected = true;
    s.announce = true;
    ++s.connections;
    after_outage = s.outage;
    s.outage = false;
    s.warned_drop = false;
  }
  s.backoff_s = s.options.reconnect_min_s;
  s.refusal.clear();
  spdlog::info("{}: connected{}", s.where, after_outage ? " again" : "");
}

void on_disconnect(mosquitto*, void* user, int rc) {
  const int saved_errno = errno;
  State& s = *static_cast<State*>(user);
  if (rc == 0 && s.stopping) {  // our own DISCONNECT at shutdown
    std::lock_guard<std::mutex> lock(s.mutex);
    s.connected = false;
    return;
  }
  record_outage(s, s.refusal.empty() ? describe(rc, saved_errno) : s.refusal);
  s.refusal.clear();
}

void on_publish(mosquitto*, void* user, int mid) {
  State& s = *static_cast<State*>(user);
  std::lock_guard<std::mutex> lock(s.mutex);
  const auto it = s.in_flight.find(mid);
  if (it == s.in_flight.end()) return;  // qos 0 (counted when handed over)
  if (it->second) ++s.stats.sent;
  s.in_flight.erase(it);
  s.settled.notify_all();
}

mosquitto* open_client(State& s) {
  const std::string id = s.options.client_id.empty() ? default_client_id() : s.options.client_id;
  mosquitto* m = mosquitto_new(id.c_str(), true, &s);
  if (m == nullptr) throw Error(s.where + ": cannot create the MQTT client: " + std::strerror(errno));
  // Only the sink's thread calls into this client, so libmosquitto's default (unthreaded) mode
  // is right: mosquitto_publish writes at once from that thread.
  const std::string status = s.options.topic_prefix + "/status";
  int rc = mosquitto_will_set(m, status.c_str(), 7, "offline", s.options.qos, true);
  if (rc == MOSQ_ERR_SUCCESS && !s.options.username.empty())
    rc = mosquitto_username_pw_set(m, s.options.username.c_str(),
                                   s.options.password.empty() ? nullptr : s.options.password.c_str());
  if (rc != MOSQ_ERR_SUCCESS) {
    mosquitto_destroy(m);
    throw UsageError(s.where + ": " + describe(rc, errno));
  }
  mosquitto_connect_callback_set(m, on_connect);
  mosquitto_disconnect_callback_set(m, on_disconnect);
  mosquitto_publish_callback_set(m, on_publish);
  return m;
}

// ---- The sink's thread ----------------------------------------------------------------------

void drain_wakeups(const State& s) {
  std::uint64_t n = 0;
  [[maybe_unused]] const ssize_t r = ::read(s.wake_fd, &n, sizeof n);
}

// Sleeps until `until` (the back-off) unless the sink stops; false when it stops.
bool wait_until(State& s, Clock::time_point until) {
  while (!s.stopping) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    if (left <= 0) return true;
    pollfd wake{s.wake_fd, POLLIN, 0};
    if (::poll(&wake, 1, static_cast<int>(std::min<long long>(left, kPollMs))) > 0) drain_wakeups(s);
  }
  return false;
}

// One non-blocking attempt (DNS aside): the TCP connect and the CONNACK finish in pump().
void connect_once(State& s) {
  errno = 0;
  const int rc = mosquitto_connect_async(s.mosq, s.options.host.c_str(), s.options.port, s.options.keepalive_s);
  if (rc != MOSQ_ERR_SUCCESS) record_outage(s, describe(rc, errno));
}

// One round of socket I/O: waits for the socket or a wake-up at most timeout_ms.
void pump(State& s, int timeout_ms) {
  const int sock = mosquitto_socket(s.mosq);
  if (sock < 0) return;
  pollfd fds[2] = {{s.wake_fd, POLLIN, 0}, {sock, POLLIN, 0}};
  if (mosquitto_want_write(s.mosq)) fds[1].events |= POLLOUT;
  if (::poll(fds, 2, timeout_ms) < 0) return;  // EINTR: the caller loops
  if (fds[0].revents != 0) drain_wakeups(s);
  if ((fds[1].revents & (POLLIN | POLLERR | POLLHUP)) != 0) mosquitto_loop_read(s.mosq, 1);
  if ((fds[1].revents & POLLOUT) != 0 && mosquitto_socket(s.mosq) >= 0) mosquitto_loop_write(s.mosq, 1);
  if (mosquitto_socket(s.mosq) >= 0) mosquitto_loop_misc(s.mosq);
}

enum class Handed { Taken, Retry };

// Hands one message to libmosquitto and books the outcome. Retry: the link just died and the
// (qos 0) message must wait for the next connection; qos 1/2 messages libmosquitto keeps and
// re-sends itself once it has a mid for them.
Handed hand(State& s, const Message& m) {
  int mid = 0;
  errno = 0;
  const int rc = mosquitto_publish(s.mosq, &mid, m.topic.c_str(), static_cast<int>(m.payload.size()), m.payload.data(),
                                   s.options.qos, m.retain);
  const int saved_errno = errno;
  std::lock_guard<std::mutex> lock(s.mutex);
  if (s.options.qos > 0 && mid != 0 && rc != MOSQ_ERR_NOMEM) {
    s.in_flight[mid] = m.counted;
    return Handed::Taken;
  }
  if (rc == MOSQ_ERR_SUCCESS) {
    if (m.counted) ++s.stats.sent;
    return Handed::Taken;
  }
  if (rc == MOSQ_ERR_NO_CONN || rc == MOSQ_ERR_CONN_LOST || rc == MOSQ_ERR_ERRNO) return Handed::Retry;
  ++s.stats.failed;  // the message itself is unsendable (size, topic): retrying cannot help
  s.stats.last_error = s.where + ": publish " + m.topic + ": " + describe(rc, saved_errno);
  if (s.stats.failed == 1) spdlog::warn("{}", s.stats.last_error);
  else spdlog::debug("{}", s.stats.last_error);
  return Handed::Taken;
}

std::vector<Message> announcement(const State& s) {
  std::vector<Message> out;
  out.push_back({s.options.topic_prefix + "/status", "online", true, false});
  if (s.options.discovery)
    for (const auto& camera : s.cameras)
      for (auto& [topic, payload] : mqtt_discovery_configs(s.options, camera))
        out.push_back({topic, payload, true, false});
  for (const auto& [topic, payload] : s.latest) out.push_back({topic, payload, true, false});
  return out;
}

// After a CONNACK (or a new camera): online, discovery and the latest states, before the queue.
void announce(State& s) {
  std::vector<Message> messages;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    if (!s.connected || !s.announce) return;
    s.announce = false;
    messages = announcement(s);
  }
  for (const auto& m : messages)
    if (hand(s, m) == Handed::Retry) return;  // the next CONNACK announces again
}

void hand_over(State& s) {
  for (;;) {
    Message m;
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      if (!s.connected || s.pending.empty() || s.in_flight.size() >= kMaxInFlight) return;
      m = std::move(s.pending.front());
      s.pending.pop_front();
      ++s.handing;
    }
    const Handed h = hand(s, m);
    std::lock_guard<std::mutex> lock(s.mutex);
    --s.handing;
    if (h == Handed::Retry) s.pending.push_front(std::move(m));
    s.settled.notify_all();
    if (h == Handed::Retry) return;
  }
}

bool is_connected(State& s) {
  std::lock_guard<std::mutex> lock(s.mutex);
  return s.connected;
}

// Clean shutdown: "offline" (retained, acknowledged or 2 s), then DISCONNECT, so the broker
// does not send the last will and subscribers see the sink leave on purpose.
void say_goodbye(State& s) {
  if (!is_connected(s)) return;
  hand(s, {s.options.topic_prefix + "/status", "offline", true, false});
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kGoodbyeTimeoutS));
  auto done = [&] {
    std::lock_guard<std::mutex> lock(s.mutex);
    return s.in_flight.empty() || !s.connected;
  };
  while (!done() && Clock::now() < deadline) pump(s, 50);
  if (mosquitto_want_write(s.mosq) && Clock::now() < deadline) pump(s, 50);
  mosquitto_disconnect(s.mosq);
  while (mosquitto_socket(s.mosq) >= 0 && Clock::now() < deadline) pump(s, 50);
}

// The sink's own loop rather than mosquitto_loop_start: libmosquitto's reconnect delay is in
// whole seconds and its thread gives up for good after a DNS or authorisation error, while an
// alert sink must keep retrying every failure (fractional back-off) until it is destroyed.
void run(State& s) {
  s.backoff_s = s.options.reconnect_min_s;
  while (!s.stopping) {
    if (mosquitto_socket(s.mosq) < 0) {
      if (wait_until(s, s.next_attempt)) connect_once(s);
      continue;
    }
    announce(s);
    hand_over(s);
    pump(s, kPollMs);
  }
  say_goodbye(s);
}

// Appends under the queue's rules: a retained message replaces a waiting one of its topic;
// a full queue drops its oldest message.
void push(State& s, Message m) {
  if (m.retain) {
    auto same = [&](const Message& q) { return q.retain && q.topic == m.topic; };
    s.pending.erase(std::remove_if(s.pending.begin(), s.pending.end(), same), s.pending.end());
  }
  if (m.resend) s.latest[m.topic] = m.payload;
  while (s.pending.size() >= s.options.max_queue) {
    s.pending.pop_front();
    ++s.stats.dropped;
    if (!s.warned_drop)
      spdlog::warn("{}: the queue of {} messages is full; dropping the oldest", s.where, s.options.max_queue);
    s.warned_drop = true;
  }
  s.pending.push_back(std::move(m));
}

void learn_camera(State& s, const std::string& camera) {
  if (std::find(s.cameras.begin(), s.cameras.end(), camera) != s.cameras.end()) return;
  s.cameras.push_back(camera);
  s.announce = true;  // its discovery configs, now if connected, else at the next CONNACK
}

void enqueue(State& s, const std::string& camera, std::vector<Message> messages) {
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    learn_camera(s, camera);
    for (auto& m : messages) push(s, std::move(m));
  }
  s.wake();
}

}  // namespace

// ---- MqttSink -------------------------------------------------------------------------------

MqttSink::MqttSink(MqttOptions options, std::vector<std::string> cameras) : state_(std::make_unique<State>()) {
  validate(options);
  init_library_once();
  State& s = *state_;
  s.options = std::move(options);
  s.where = "mqtt " + s.options.host + ":" + std::to_string(s.options.port);
  for (const auto& camera : cameras) learn_camera(s, camera);
  s.wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (s.wake_fd < 0) throw Error(s.where + ": eventfd: " + std::strerror(errno));
  s.mosq = open_client(s);
  s.thread = std::thread([&s] { run(s); });
}

MqttSink::~MqttSink() {
  state_->stopping = true;
  state_->wake();
  if (state_->thread.joinable()) state_->thread.join();
}

void MqttSink::publish(const AlertEvent& event) {
  const MqttOptions& o = state_->options;
  const std::string base = o.topic_prefix + "/" + mqtt_topic_segment(event.camera) + "/";
  std::vector<Message> messages;
  // Snapshot and attributes first: whoever reacts to the alarm finds them already there.
  if (event.kind == "alert" && o.snapshots && !event.snapshot_jpeg.empty())
    messages.push_back({base + "snapshot", event.snapshot_jpeg, true});
  messages.push_back({base + "event", json_text(alert_json(event, false)), false});
  if (event.kind == "alert") messages.push_back({base + "alarm", "ON", true, true, true});
  if (event.kind == "closed") messages.push_back({base + "alarm", "OFF", true, true, true});
  enqueue(*state_, event.camera, std::move(messages));
}

void MqttSink::camera_state(const std::string& camera, const std::string& state) {
  const std::string topic = state_->options.topic_prefix + "/" + mqtt_topic_segment(camera) + "/status";
  enqueue(*state_, camera, {{topic, state, true, true, true}});
}

void MqttSink::flush(double timeout_s) {
  State& s = *state_;
  s.wake();
  const auto timeout = std::chrono::duration<double>(std::max(0.0, timeout_s));
  std::unique_lock<std::mutex> lock(s.mutex);
  s.settled.wait_for(lock, timeout, [&] { return s.flushed(); });
}

SinkStats MqttSink::stats() const {
  const State& s = *state_;
  std::lock_guard<std::mutex> lock(s.mutex);
  SinkStats out = s.stats;
  out.queued = static_cast<std::int64_t>(s.pending.size() + s.handing);
  for (const auto& [mid, counted] : s.in_flight) out.queued += counted ? 1 : 0;
  return out;
}

bool MqttSink::connected() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->connected;
}

std::int64_t MqttSink::connections() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->connections;
}

}  // namespace oad2d::alerts
