#pragma once
// MqttSink: the alerts of `oad2d watch` on an MQTT broker, laid out as Home Assistant expects
// (MQTT discovery), through libmosquitto (Debian's libmosquitto 2.0). Torch-free, OpenCV-free.
//
// Inputs: AlertEvent values (publish) and camera stream states (camera_state), from any thread.
// Outputs, with <p> = topic_prefix and <cam> = mqtt_topic_segment(camera):
//   <p>/status           retained  "online" once connected; "offline" at a clean shutdown and
//                                  as the last will (the broker says it when the link dies)
//   <p>/<cam>/status     retained  the camera's state: "online" | "reconnecting" | "offline"
//   <p>/<cam>/event      qos       alert_json(event, false) of every event (alert, clip, closed)
//   <p>/<cam>/alarm      retained  "ON" on an alert, "OFF" when the event closes
//   <p>/<cam>/snapshot   retained  the alert's JPEG bytes (options.snapshots, non-empty JPEG)
//   <d>/binary_sensor/oad2d_<id>/config, <d>/camera/oad2d_<id>/config   retained discovery
//       configs (d = discovery_prefix, id = mqtt_discovery_id(camera)) of each camera, sent at
//       every (re)connection so a broker restarted without persistence learns them again
//       (a camera first seen in publish / camera_state gets them then).
// The latest <p>/<cam>/status and <p>/<cam>/alarm are sent again at each reconnection too.
//
// Delivery: publish() only queues (bounded by max_queue; beyond it the oldest message is
// dropped and counted; a retained message replaces a waiting one of the same topic, since
// only the latest state matters). One thread of the sink's own connects (never in the
// caller's thread), hands queued messages to libmosquitto while connected, and after a lost
// connection retries with exponential back-off (reconnect_min_s doubling up to
// reconnect_max_s). QoS 1/2 messages that were on the wire when the link died are re-sent by
// libmosquitto after the reconnection. stats().sent counts the broker's acknowledgements
// (qos 0: a successful hand-over); the status and discovery messages the sink sends on its
// own are not counted.
//
//   MqttOptions o;
//   o.host = "broker.local";
//   MqttSink mqtt(o, {"door", "hall"});
//   mqtt.publish(event);      // returns at once
//   mqtt.flush(5.0);          // at shutdown: wait up to 5 s for the broker's acks
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "oad2d/alerts/sink.hpp"

namespace oad2d::alerts {

struct MqttOptions {
  std::string host = "127.0.0.1";
  int port = 1883;                          // 1..65535
  std::string topic_prefix = "oad2d";       // no '+' or '#', not empty
  std::string client_id;                    // "" -> "oad2d-<hostname>-<pid>"
  std::string username, password;           // "" = anonymous
  int keepalive_s = 30;                     // 0 (off) or 5..65535 (libmosquitto's range)
  int qos = 1;                              // of every message the sink sends
  bool discovery = true;                    // Home Assistant MQTT discovery configs
  std::string discovery_prefix = "homeassistant";
  bool snapshots = true;                    // publish the alert's JPEG to <prefix>/<cam>/snapshot
  std::size_t max_queue = 256;              // messages waiting while the broker is unreachable
  double reconnect_min_s = 0.5, reconnect_max_s = 30;  // back-off between connection attempts
};

class MqttSink : public AlertSink {
 public:
  // Returns at once: the connection is made on the sink's thread, and an unreachable broker is
  // reported (log, stats().last_error) and retried, never thrown. Throws UsageError for bad
  // options (port, qos, keepalive, prefixes, max_queue, back-off, password without username).
  MqttSink(MqttOptions options, std::vector<std::string> cameras);
  // Publishes "offline" on <prefix>/status (waiting at most 2 s for the ack), disconnects
  // cleanly and stops the thread. Messages still queued are abandoned: call flush() first.
  // A host-name lookup under way (libmosquitto's getaddrinfo blocks) is waited for.
  ~MqttSink() override;
  MqttSink(const MqttSink&) = delete;
  MqttSink& operator=(const MqttSink&) = delete;

  std::string name() const override { return "mqtt"; }
  void publish(const AlertEvent& event) override;  // queues, never blocks on the network
  void camera_state(const std::string& camera, const std::string& state) override;
  // Waits until every queued message is acknowledged, or timeout_s has passed.
  void flush(double timeout_s) override;
  SinkStats stats() const override;
  bool connected() const;         // CONNACK received and the link not lost since
  std::int64_t connections() const;  // successful connections so far (1 + reconnections)

  struct State;  // shared with the sink's thread and libmosquitto's callbacks

 private:
  std::unique_ptr<State> state_;
};

// A camera name as one topic level: '/', '+', '#', whitespace and control characters become
// '_' (they would split the level or act as wildcards); "" becomes "_". Names that are not
// valid UTF-8 (MQTT topics must be) get '_' for every non-ASCII byte.
std::string mqtt_topic_segment(const std::string& camera);

// A camera name as a Home Assistant object id ([A-Za-z0-9_-], anything else '_'), which the
// discovery topics and unique ids use: Home Assistant ignores configs with other characters.
std::string mqtt_discovery_id(const std::string& camera);

// The discovery configs of one camera: {topic, JSON payload} of the binary_sensor (alarm) and
// the camera (snapshot). Free so the tests can check them without a broker.
std::vector<std::pair<std::string, std::string>> mqtt_discovery_configs(const MqttOptions& options,
                                                                        const std::string& camera);

}  // namespace oad2d::alerts
