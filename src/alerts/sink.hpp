#pragma once
// AlertSink: one destination of alerts (event log, webhook, MQTT). The watch loop calls publish()
// from its own threads and must never wait for a network: a sink queues and returns, delivers
// on its own thread, and counts what it could not deliver. Torch-free, OpenCV-free.
#include <cstdint>
#include <string>

#include "oad2d/alerts/alert.hpp"

namespace oad2d::alerts {

struct SinkStats {
  std::int64_t sent = 0;      // delivered (the receiver acknowledged)
  std::int64_t failed = 0;    // given up on after the retries
  std::int64_t dropped = 0;   // never tried: the queue was full
  std::int64_t queued = 0;    // waiting now
  std::string last_error;     // "" when none yet
};

class AlertSink {
 public:
  virtual ~AlertSink() = default;
  virtual std::string name() const = 0;  // "log", "webhook", "mqtt": the metrics' sink label
  // Queue the event; never blocks on the network.
  virtual void publish(const AlertEvent& event) = 0;
  // A camera's stream state changed: "online" | "reconnecting" | "offline". Default: ignored.
  virtual void camera_state(const std::string& camera, const std::string& state) { (void)camera, (void)state; }
  // At shutdown: deliver what is queued, waiting at most timeout_s; then stop.
  virtual void flush(double timeout_s) { (void)timeout_s; }
  virtual SinkStats stats() const = 0;
};

}  // namespace oad2d::alerts
