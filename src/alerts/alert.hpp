#pragma once
// AlertEvent: what `oad2d watch` tells the outside world about an abnormal event — the one value
// every alert sink takes (event log, webhook, MQTT, the status page). Serialised once, by
// alert_json(). Torch-free, OpenCV-free.
//
// An event's life (pipeline/watch_events.hpp decides it):
//   "alert"   the event opened: a person turned abnormal. Raised once per event, as soon as
//             the verdict is in, with a snapshot (JPEG, skeleton drawn).
//   "clip"    the short clip around the event is written (a few seconds after the alert,
//             once the seconds after the event's start have been seen).
//   "closed"  the person was normal again for a while, left the view, or the stream/process
//             ended; close_reason says which.
#include <cstdint>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "oad2d/core/text_encoding.hpp"

namespace oad2d::alerts {

struct AlertEvent {
  std::string kind;            // "alert" | "clip" | "closed"
  std::string event_id;        // unique: "<camera>-<run start, UTC compact>-<n>"
  std::string camera;          // the camera's name (config or --name; default cam0, cam1, ...)
  int person_id = -1;          // the camera's person id (a new id for a re-entry)
  std::string condition;       // one of the condition classes (detect/classes.hpp), e.g. falling_down
  double confidence = std::numeric_limits<double>::quiet_NaN();  // NaN when the backend gives none (LLM)
  double start_s = 0, end_s = 0;   // the event's span, seconds of the camera's stream time
  std::string start_time;      // ISO-8601 UTC wall clock of start_s
  std::string time;            // ISO-8601 UTC wall clock of this message
  std::string explanation;     // plain words: what the person did and why it is abnormal
  std::string snapshot_jpeg;   // "alert": JPEG bytes (skeleton drawn); empty otherwise
  std::string snapshot_file;   // path of the snapshot on disk ("" when not written)
  std::string clip_file;       // "clip": path of the clip (.avi, MJPEG)
  std::string privacy;         // "full" | "skeleton": what the snapshot and clip show
  std::string close_reason;    // "closed": "normal again" | "person lost" | "stream ended" | "shutdown"
  // "alert": wall seconds from the arrival of the frame at end_s to the alert (the delay a
  // person on the floor waits for it), and the stream time of the newest frame the deciding
  // verdict read (decided_at_s − end_s: how much motion after the event it needed).
  double latency_s = std::numeric_limits<double>::quiet_NaN();
  double decided_at_s = std::numeric_limits<double>::quiet_NaN();
};

// The event as JSON. With embed_snapshot the JPEG goes in as base64 ("snapshot_jpeg_base64"),
// which the webhook posts; the event log keeps the file path only.
nlohmann::ordered_json alert_json(const AlertEvent& event, bool embed_snapshot);

using oad2d::base64_encode;  // core/text_encoding.hpp

// JSON text that never throws: a camera name, file name or explanation that is not UTF-8 gets
// U+FFFD instead of aborting the line (identical to dump() for valid text).
std::string json_text(const nlohmann::ordered_json& j);
std::string json_text(const nlohmann::json& j);

// A number, or null where it is NaN or infinite (JSON has neither).
nlohmann::ordered_json number_or_null(double v);

// ISO-8601 UTC with milliseconds ("2026-12-25T09:12:03.250Z") of a system_clock time in seconds.
std::string iso8601_utc(double unix_seconds);
double unix_now();

}  // namespace oad2d::alerts
