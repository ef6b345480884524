#pragma once
// Metrics: counters and gauges with labels, exposed in the Prometheus text format (version
// 0.0.4: "# HELP", "# TYPE", `name{label="value"} number`). Thread-safe: any thread may add to
// a counter or set a gauge while /metrics renders.
//
// Written here rather than taken from a library: Debian bookworm packages no Prometheus client
// for C++ (prometheus-cpp is not in it), and the format is a few lines of text.
//
//   Metrics m;
//   Metric& frames = m.counter("oad2d_frames_total", "Frames read", {{"camera", "door"}});
//   frames.add(1);
//   std::string text = m.prometheus_text();
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace oad2d::alerts {

using Labels = std::vector<std::pair<std::string, std::string>>;

class Metric {
 public:
  void add(double v);            // counters and gauges
  void set(double v);            // gauges (a counter may be set from a sink's own total)
  double value() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> value_{0.0};
};

class Metrics {
 public:
  // The same (name, labels) returns the same metric; a name keeps its first help and type.
  // References stay valid for the registry's life.
  Metric& counter(const std::string& name, const std::string& help, const Labels& labels = {});
  Metric& gauge(const std::string& name, const std::string& help, const Labels& labels = {});
  std::string prometheus_text() const;
  // The value of (name, labels), or NaN when it does not exist (tests, /health).
  double value(const std::string& name, const Labels& labels = {}) const;

 private:
  struct Family {
    std::string help, type;
    std::map<std::string, std::unique_ptr<Metric>> series;  // rendered label set → metric
  };
  Metric& get(const std::string& name, const std::string& help, const std::string& type, const Labels& labels);
  mutable std::mutex mutex_;
  std::map<std::string, Family> families_;
};

// `{a="x",b="y"}` with the format's escapes (backslash, quote, newline); "" for no labels.
std::string prometheus_labels(const Labels& labels);

}  // namespace oad2d::alerts
