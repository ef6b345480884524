#pragma once
// EventLog: the alerts as JSON lines (alert_json, no embedded JPEG), on stdout and appended to
// an event log file. Each event is one write(2) of one line to a file opened O_APPEND, then
// fsync'd: a crash or power cut loses at most the event being written, never an earlier one,
// and a half line can only be the last one (readers skip it: read_event_log).
//
// Local and fast, so it writes synchronously (unlike the network sinks).
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "oad2d/alerts/sink.hpp"

namespace oad2d::alerts {

class EventLog : public AlertSink {
 public:
  // path "" = no file; out nullptr = no stdout copy. Throws InputError when the file cannot be
  // opened for appending (its folder is created).
  EventLog(const std::string& path, std::FILE* out);
  ~EventLog() override;
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;

  std::string name() const override { return "log"; }
  void publish(const AlertEvent& event) override;
  SinkStats stats() const override;
  // Any JSON line (camera state changes, start and stop records) in the same stream.
  void write_line(const std::string& json_line);

 private:
  std::string path_;
  std::FILE* out_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  SinkStats stats_;
};

// The complete JSON lines of an event log (a torn last line is skipped). Throws InputError
// naming the file and line for a line in the middle that is not JSON.
std::vector<nlohmann::json> read_event_log(const std::string& path);

}  // namespace oad2d::alerts
