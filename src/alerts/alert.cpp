#include "oad2d/alerts/alert.hpp"

#include <chrono>
#include <cmath>
#include <ctime>

namespace oad2d::alerts {

std::string json_text(const nlohmann::ordered_json& j) {
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}
std::string json_text(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string iso8601_utc(double unix_seconds) {
  const double whole = std::floor(unix_seconds);
  const std::time_t t = static_cast<std::time_t>(whole);
  int ms = static_cast<int>(std::lround((unix_seconds - whole) * 1000.0));
  std::tm tm{};
  gmtime_r(&t, &tm);
  if (ms >= 1000) ms = 999;
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char millis[16];
  std::snprintf(millis, sizeof millis, ".%03dZ", ms);
  return std::string(buf) + millis;
}

nlohmann::ordered_json number_or_null(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; }

nlohmann::ordered_json alert_json(const AlertEvent& e, bool embed_snapshot) {
  nlohmann::ordered_json j;
  j["type"] = e.kind;
  j["event_id"] = e.event_id;
  j["camera"] = e.camera;
  j["person"] = e.person_id;
  j["condition"] = e.condition;
  j["confidence"] = number_or_null(e.confidence);
  j["start_s"] = e.start_s;
  j["end_s"] = e.end_s;
  j["start_time"] = e.start_time;
  j["time"] = e.time;
  j["explanation"] = e.explanation;
  j["privacy"] = e.privacy;
  if (!e.snapshot_file.empty()) j["snapshot_file"] = e.snapshot_file;
  if (embed_snapshot && !e.snapshot_jpeg.empty()) j["snapshot_jpeg_base64"] = base64_encode(e.snapshot_jpeg);
  if (!e.clip_file.empty()) j["clip_file"] = e.clip_file;
  if (!e.close_reason.empty()) j["close_reason"] = e.close_reason;
  if (e.kind == "alert") {
    j["latency_s"] = number_or_null(e.latency_s);
    j["decided_at_s"] = number_or_null(e.decided_at_s);
  }
  return j;
}

}  // namespace oad2d::alerts
